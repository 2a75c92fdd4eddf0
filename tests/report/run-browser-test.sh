#!/usr/bin/env bash
# Usage: run-browser-test.sh COPLAN SOURCE_DIR WORK_DIR [SCREENSHOT.png]
# Runs the stool's Test 2 with a broken central frame on the simulator (a failure, retractions,
# the error button, forces), writes its report, opens it in headless Chromium and checks the
# page against the trace (tests/report/browser-test.js). Exit 77: skipped.
set -euo pipefail
coplan=$1 src=$2 work=$3 shot=${4:-$3/report.png}
chromium=${COPLAN_CHROMIUM:-$(command -v chromium || true)}
if [ -z "$chromium" ] || ! command -v node >/dev/null || ! command -v npm >/dev/null; then
  echo "report.browser: skipped (needs chromium, node and npm; tools/bootstrap.sh installs them)"
  exit 77
fi
mkdir -p "$work"
modules="$work/node"
if [ ! -f "$modules/node_modules/puppeteer-core/package.json" ]; then
  mkdir -p "$modules"
  if ! (cd "$modules" && npm install --no-audit --no-fund --loglevel=error --no-save \
          puppeteer-core@25 >"$work/npm.log" 2>&1); then
    echo "report.browser: skipped (npm could not install puppeteer-core; see $work/npm.log)"
    exit 77
  fi
fi
cd "$work"
"$coplan" run "$src/domains/stool/test2_case1.task" --backend sim --seed 1 --quiet \
  --faults "$src/tests/scenario/case2_broken_frame.json" \
  --trace "$work/run.jsonl" --report "$work/report.html" >/dev/null
# A long run: the header of this one, then 100000 generated events (tests/report/long-trace.js).
node "$src/tests/report/long-trace.js" "$work/run.jsonl" 100000 >"$work/long.jsonl"
"$coplan" report "$work/long.jsonl" -o "$work/long.html"
NODE_PATH="$modules/node_modules" COPLAN_CHROMIUM="$chromium" COPLAN_BIG_REPORT="$work/long.html" \
  node "$src/tests/report/browser-test.js" "$work/report.html" "$work/run.jsonl" "$shot"
