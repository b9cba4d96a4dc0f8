// Benchmark helper (not a test): N WebSocket clients of mbemud's web console for D seconds,
// each counting the update frames it receives; prints one line per client and the total.
// usage: NODE_PATH=build/tests/web/browser/node_modules node ws_clients.js PORT N D
'use strict';
const WebSocket = require('ws');  // a dependency of puppeteer-core (tests/web/package.json)

const [port, n, seconds] = process.argv.slice(2).map(Number);
const counts = new Array(n).fill(0);
const sockets = [];
function open(i, tries) {
  const ws = new WebSocket(`ws://127.0.0.1:${port}/ws`, { headers: { Origin: `http://127.0.0.1:${port}` } });
  ws.on('message', () => counts[i]++);
  ws.on('error', () => { if (tries > 0) setTimeout(() => open(i, tries - 1), 500); });
  sockets[i] = ws;
}
for (let i = 0; i < n; i++) open(i, 20);
setTimeout(() => {
  counts.forEach((c, i) => console.log(`client ${i}: ${c} updates (${(c / seconds).toFixed(1)}/s)`));
  console.log(`total: ${counts.reduce((a, b) => a + b, 0)} updates to ${n} clients in ${seconds} s`);
  for (const ws of sockets) ws.terminate();
  process.exit(0);
}, seconds * 1000);
