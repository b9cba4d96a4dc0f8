// Browser tests of mbemud's web console (CTest web_browser, run by browser_test.sh): Debian's
// chromium, headless, driven by puppeteer-core. Runs mbemud on the demo terrain with the web
// console and Modbus on free loopback ports and checks, in a real browser: the ping counter
// rises, the swath and chart canvases draw, a Stop click with the token stops pinging (the
// Modbus status agrees), without the token the controls are refused, and a page from another
// origin cannot post controls. Screenshots go to <out>/screenshots/.
// usage: node browser_test.js MBEMUD REPO_DIR OUT_DIR
'use strict';
const { spawn } = require('child_process');
const fs = require('fs');
const http = require('http');
const net = require('net');
const path = require('path');
const puppeteer = require('puppeteer-core');

const [mbemud, repo, out] = process.argv.slice(2);
const shots = path.join(out, 'screenshots');
fs.mkdirSync(shots, { recursive: true });
let failures = 0;
function check(ok, what) {
  console.log(`${ok ? 'ok' : 'FAILED'}: ${what}`);
  if (!ok) failures++;
}

function freePort() {
  return new Promise((resolve, reject) => {
    const s = net.createServer();
    s.on('error', reject);
    s.listen(0, '127.0.0.1', () => { const p = s.address().port; s.close(() => resolve(p)); });
  });
}

// Modbus TCP, FC 4 (input registers) at address 6: the status bits (bit 0 = pinging).
function modbusPinging(port) {
  return new Promise((resolve, reject) => {
    const c = net.connect(port, '127.0.0.1', () =>
      c.write(Buffer.from([0, 1, 0, 0, 0, 6, 1, 4, 0, 6, 0, 1])));
    c.setTimeout(5000, () => { c.destroy(); reject(new Error('modbus timeout')); });
    let buf = Buffer.alloc(0);
    c.on('data', (d) => {
      buf = Buffer.concat([buf, d]);
      if (buf.length >= 11) { c.end(); resolve((buf.readUInt16BE(9) & 1) === 1); }
    });
    c.on('error', reject);
  });
}

function getJson(port, p) {
  return new Promise((resolve, reject) => {
    http.get({ host: '127.0.0.1', port, path: p }, (res) => {
      let body = '';
      res.on('data', (d) => (body += d));
      res.on('end', () => resolve(JSON.parse(body)));
    }).on('error', reject);
  });
}

// Pixels drawn on a canvas (alpha > 0).
async function inkOf(page, id) {
  return page.$eval(`#${id}`, (c) => {
    const d = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;
    let n = 0;
    for (let i = 3; i < d.length; i += 4) if (d[i] > 0) n++;
    return n;
  });
}

async function main() {
  const [webPort, modbusPort, otherPort] = [await freePort(), await freePort(), await freePort()];
  const dir = fs.mkdtempSync(path.join(out, 'run-'));
  const config = path.join(dir, 'mbemud.yaml');
  fs.writeFileSync(config, `
sonar: {simulation_file: ${repo}/config/sim-example.yaml}
terrain: {file: ${repo}/data/terrain/JD211_public_Release_1-4_UTM.bag}
sound_velocity: {profile_file: ${repo}/config/svp/bering_summer.csv}
navigation:
  stale_after_s: 2.0
  inputs:
    - name: builtin
      type: builtin
      builtin:
        waypoints_deg: [[65.3083176, -168.4078415], [65.3076116, -168.3671228]]
        speed_m_s: 2.5
        output_rate_hz: 20
outputs:
  kmall_udp: {enabled: false}
modbus: {enabled: true, bind_address: 127.0.0.1, port: ${modbusPort}}
kcontroller: {port: 0}
web: {enabled: true, bind_address: 127.0.0.1, port: ${webPort}}
`);
  const daemon = spawn(mbemud, ['--config', config, '--duration-s', '240'], { stdio: ['ignore', 'ignore', 'pipe'] });
  let log = '';
  const url = await new Promise((resolve, reject) => {
    const timer = setTimeout(() => reject(new Error('no console URL in the log:\n' + log)), 60000);
    daemon.stderr.on('data', (d) => {
      log += d;
      const m = log.match(/web console: (http:\/\/127\.0\.0\.1:\d+\/\?token=[0-9a-f]+)/);
      if (m) { clearTimeout(timer); resolve(m[1]); }
    });
    daemon.on('exit', (code) => reject(new Error(`mbemud exited (${code}):\n${log}`)));
  });
  check(url.startsWith(`http://127.0.0.1:${webPort}/?token=`), `the console URL is logged: ${url}`);
  const origin = `http://127.0.0.1:${webPort}`;
  const token = new URL(url).searchParams.get('token');

  // A page of another origin that tries to post controls, with and without the token.
  const other = http.createServer((req, res) => {
    res.setHeader('Content-Type', 'text/html');
    res.end(`<!doctype html><script>
      window.results = [];
      (async () => {
        for (const opts of [
          { method: 'POST', headers: { 'Content-Type': 'application/json', Authorization: 'Bearer ${token}' }, body: '{"pinging": true}' },
          { method: 'POST', mode: 'no-cors', headers: { 'Content-Type': 'text/plain' }, body: '{"pinging": true}' }]) {
          try { const r = await fetch('${origin}/api/control', opts); window.results.push(r.type + ':' + r.status); }
          catch (e) { window.results.push('error'); }
        }
        window.done = true;
      })();
    </script>`);
  }).listen(otherPort, '127.0.0.1');

  const browser = await puppeteer.launch({
    executablePath: process.env.CHROMIUM || '/usr/bin/chromium',
    headless: true,
    args: ['--no-sandbox', '--disable-gpu', '--disable-dev-shm-usage'],
  });
  try {
    const page = await browser.newPage();
    await page.setViewport({ width: 1280, height: 860 });
    await page.goto(url + '#swath', { waitUntil: 'load' });
    // The ping counter rises.
    await page.waitForFunction(() => Number(document.getElementById('pings').textContent) > 0, { timeout: 60000 });
    const first = Number(await page.$eval('#pings', (e) => e.textContent));
    await page.waitForFunction((n) => Number(document.getElementById('pings').textContent) > n, { timeout: 30000 }, first);
    check(true, `the ping counter rises from ${first}`);
    await page.waitForFunction(() => document.getElementById('auth').textContent === 'controls', { timeout: 10000 });
    // The swath draws.
    await page.waitForFunction(() => document.getElementById('swath-info').textContent.includes('beams'), { timeout: 30000 });
    const swathInk = await inkOf(page, 'swath');
    check(swathInk > 1000, `the swath canvas draws (${swathInk} pixels)`);
    await page.screenshot({ path: path.join(shots, 'swath.png') });
    // The chart draws (hillshade, ship, track).
    await page.click('#tabs button[data-page="chart"]');
    await page.waitForFunction(() => document.getElementById('chart-info').textContent.includes('track'), { timeout: 30000 });
    const chartInk = await inkOf(page, 'chart');
    check(chartInk > 10000, `the chart canvas draws (${chartInk} pixels)`);
    await page.screenshot({ path: path.join(shots, 'chart.png') });
    for (const p of ['waterfall', 'status']) {
      await page.click(`#tabs button[data-page="${p}"]`);
      await new Promise((r) => setTimeout(r, 1500));
      await page.screenshot({ path: path.join(shots, `${p}.png`) });
    }

    // Without the token: read-only, and a post is refused.
    const ro = await browser.newPage();
    await ro.setViewport({ width: 1280, height: 860 });
    await ro.goto(origin + '/#controls', { waitUntil: 'load' });
    await ro.waitForFunction(() => document.getElementById('auth').textContent === 'read-only', { timeout: 10000 });
    check(await ro.$eval('#stop', (b) => b.disabled), 'without the token the Stop button is disabled');
    const status = await ro.evaluate(async () => (await fetch('/api/control', { method: 'POST',
      headers: { 'Content-Type': 'application/json' }, body: '{"pinging": false}' })).status);
    check(status === 401, `without the token a control post is refused (${status})`);
    check(await modbusPinging(modbusPort), 'Modbus: still pinging after the refused post');
    await ro.screenshot({ path: path.join(shots, 'controls-read-only.png') });
    await ro.close();

    // With the token: Stop stops pinging, and Modbus says so.
    await page.bringToFront();  // a background tab is throttled
    await page.click('#tabs button[data-page="controls"]');
    await page.click('#stop');
    await page.waitForFunction(() => document.getElementById('state').textContent === 'stopped', { timeout: 10000 });
    check(true, 'a Stop click with the token shows "stopped"');
    check(!(await modbusPinging(modbusPort)), 'Modbus: the status bit says not pinging');
    await page.screenshot({ path: path.join(shots, 'controls.png') });

    // Another origin cannot start it again, even knowing the token.
    const evil = await browser.newPage();
    await evil.goto(`http://127.0.0.1:${otherPort}/`, { waitUntil: 'load' });
    await evil.waitForFunction(() => window.done === true, { timeout: 10000 });
    const results = await evil.evaluate(() => window.results);
    check(results[0] === 'error', `a cross-origin post with the token fails in the browser (${results[0]})`);
    check(!(await modbusPinging(modbusPort)), 'Modbus: still stopped after the cross-origin posts');
    const st = await getJson(webPort, '/api/status');
    check(st.web.refused.bad_origin >= 1, `the console counted the foreign origin (${st.web.refused.bad_origin})`);
    check(st.pinging === false, 'GET /api/status: pinging false');
  } finally {
    await browser.close();
    other.close();
    daemon.kill('SIGTERM');
  }
  const code = await new Promise((resolve) => (daemon.exitCode !== null ? resolve(daemon.exitCode) : daemon.on('exit', resolve)));
  check(code === 0, `mbemud stopped cleanly (${code})`);
  fs.rmSync(dir, { recursive: true, force: true });
  console.log(failures === 0 ? 'all browser checks passed' : `${failures} browser check(s) failed`);
  process.exit(failures === 0 ? 0 : 1);
}

main().catch((e) => { console.error('FAILED:', e); process.exit(1); });
