#!/usr/bin/env bash
# CTest web_browser: installs the pinned puppeteer-core into the build tree (npm ci, nothing
# downloaded at run time but the package itself on the first run; it uses /usr/bin/chromium)
# and runs browser_test.js. Skips (MBEMU-SKIPPED) without chromium, node/npm or the package.
# usage: browser_test.sh MBEMUD SOURCE_DIR BUILD_DIR REPO_DIR
set -euo pipefail
mbemud=$1 src=$2 build=$3 repo=$4
chromium=${CHROMIUM:-/usr/bin/chromium}
if [[ ! -x $chromium ]]; then echo "MBEMU-SKIPPED: chromium is not installed ($chromium)"; exit 0; fi
if ! command -v node >/dev/null || ! command -v npm >/dev/null; then
  echo "MBEMU-SKIPPED: node and npm are not installed"; exit 0
fi
if [[ ! -f $repo/data/terrain/JD211_public_Release_1-4_UTM.bag ]]; then
  echo "MBEMU-SKIPPED: the demo terrain is missing"; exit 0
fi
mod=$build/browser
mkdir -p "$mod"
if ! cmp -s "$src/package-lock.json" "$mod/package-lock.json" || [[ ! -d $mod/node_modules/puppeteer-core ]]; then
  cp "$src/package.json" "$src/package-lock.json" "$mod/"
  # puppeteer-core never downloads a browser; the variable keeps any helper from trying.
  if ! (cd "$mod" && PUPPETEER_SKIP_DOWNLOAD=1 npm ci --no-audit --no-fund --prefer-offline >npm.log 2>&1); then
    echo "MBEMU-SKIPPED: npm could not install puppeteer-core (see $mod/npm.log)"; exit 0
  fi
fi
cd "$mod"
CHROMIUM=$chromium NODE_PATH=$mod/node_modules exec node "$src/browser_test.js" "$mbemud" "$repo" "$build"
