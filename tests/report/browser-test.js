// The report as a person sees it: opened in headless Chromium, a screenshot taken, and the page
// checked against the trace it was made from: a lane per agent, one bar per executed attempt on
// each of its agents' lanes with the right start and end, a failure mark per failed attempt and
// a retraction mark per retraction where the trace has them, zooming in draws the attempts in
// view, and no console errors.
// Usage: node browser-test.js REPORT.html TRACE.jsonl SCREENSHOT.png
'use strict';
const fs = require('fs');
const path = require('path');
const puppeteer = require('puppeteer-core');

const [reportPath, tracePath, shotPath] = process.argv.slice(2);
let passed = 0, failed = 0;
function check(ok, what) {
  if (ok) {
    passed++;
  } else {
    failed++;
    console.log('FAILED: ' + what);
  }
}

// What the trace says the page must show.
function expected() {
  const lines = fs.readFileSync(tracePath, 'utf8').split('\n').filter(l => l.length);
  const header = JSON.parse(lines[0]);
  const agents = header.plan.agents.map(a => a.name);
  const attempts = [], open = {}, agentsOf = {}, failures = [], retractions = [];
  let makespan = 0;
  for (const line of lines.slice(1)) {
    const e = JSON.parse(line);
    if (e.event === 'operator_started') {
      open[e.op] = {op: e.op, attempt: e.attempt, agents: e.agents, start: e.t, end: null};
      agentsOf[e.op] = e.agents;
      attempts.push(open[e.op]);
    } else if (['operator_succeeded', 'operator_failed', 'operator_cancelled'].includes(e.event)) {
      if (open[e.op]) open[e.op].end = e.t;
      delete open[e.op];
      if (e.event === 'operator_failed') failures.push({op: e.op, t: e.t, timeout: e.reason === 'timeout'});
    } else if (e.event === 'operator_retracted') {
      retractions.push({op: e.op, t: e.t});
    } else if (e.event === 'summary') {
      makespan = e.makespan;
    }
  }
  for (const a of attempts) if (a.end === null) a.end = makespan;
  return {agents, attempts, failures, retractions, agentsOf, makespan};
}

(async () => {
  const want = expected();
  const browser = await puppeteer.launch({
    executablePath: process.env.COPLAN_CHROMIUM || '/usr/bin/chromium',
    headless: true,
    args: ['--no-sandbox', '--disable-gpu', '--headless=new', '--allow-file-access-from-files'],
  });
  const errors = [];
  try {
    const page = await browser.newPage();
    page.on('console', m => { if (m.type() === 'error') errors.push(m.text()); });
    page.on('pageerror', e => errors.push(String(e)));
    page.on('requestfailed', r => errors.push('request failed: ' + r.url()));
    const requests = [];
    page.on('request', r => requests.push(r.url()));
    await page.setViewport({width: 1240, height: 900});
    await page.goto('file://' + path.resolve(reportPath), {waitUntil: 'load'});
    check(requests.every(u => u.startsWith('file://') || u.startsWith('data:')),
          'the page loads nothing from the network: ' + requests.join(' '));

    const page_ = await page.evaluate(() => {
      const svg = document.getElementById('gantt');
      const lanes = [...svg.querySelectorAll('g.lane')].map(g => g.dataset.agent);
      const bars = [...svg.querySelectorAll('#static rect.bar')].map(r => ({
        agent: r.dataset.agent, op: +r.dataset.op, attempt: +r.dataset.attempt,
        x: r.x.baseVal.value, width: r.width.baseVal.value,
        cls: r.getAttribute('class'),
      }));
      const marks = kind => [...svg.querySelectorAll('#static path.mark.' + kind)].map(p => ({
        t: +p.dataset.t, row: +p.dataset.row,
        x: p.transform.baseVal.consolidate().matrix.e,
      }));
      return {
        x0: +svg.dataset.x0, width: +svg.dataset.width, end: +svg.dataset.end, lanes, bars,
        failures: marks('failure'), timeouts: marks('timeout'), retractions: marks('retraction'),
        shown: svg.getBoundingClientRect().width > 0 && svg.getBoundingClientRect().height > 0,
      };
    });
    const X = t => page_.x0 + t / page_.end * page_.width;
    const near = (a, b) => Math.abs(a - b) <= 0.02;

    check(page_.shown, 'the timeline is drawn');
    check(JSON.stringify(page_.lanes) === JSON.stringify(want.agents),
          'a lane per agent: ' + page_.lanes + ' vs ' + want.agents);
    const lanesWanted = want.attempts.reduce((n, a) => n + a.agents.length, 0);
    check(page_.bars.length === lanesWanted,
          'one bar per attempt and agent: ' + page_.bars.length + ' vs ' + lanesWanted);
    for (const a of want.attempts) {
      for (const agent of a.agents) {
        const bar = page_.bars.find(b => b.op === a.op && b.attempt === a.attempt && b.agent === agent);
        check(bar !== undefined, `a bar for operator ${a.op} attempt ${a.attempt} on ${agent}`);
        if (!bar) continue;
        check(near(bar.x, X(a.start)), `operator ${a.op} attempt ${a.attempt} starts at ${a.start} s`);
        const w = Math.max(1, X(a.end) - X(a.start));
        check(near(bar.width, w), `operator ${a.op} attempt ${a.attempt} ends at ${a.end} s`);
      }
    }
    const onLanes = list => list.reduce((n, f) => n + (want.agentsOf[f.op] || []).length, 0);
    const fails = want.failures.filter(f => !f.timeout), timeouts = want.failures.filter(f => f.timeout);
    check(want.failures.length > 0 && want.retractions.length > 0,
          'the run has failures and retractions to show');
    check(page_.failures.length === onLanes(fails),
          'failure marks: ' + page_.failures.length + ' vs ' + onLanes(fails));
    check(page_.timeouts.length === onLanes(timeouts), 'timeout marks');
    check(page_.retractions.length === onLanes(want.retractions),
          'retraction marks: ' + page_.retractions.length + ' vs ' + onLanes(want.retractions));
    for (const f of fails) {
      check(page_.failures.some(m => near(m.t, f.t) && near(m.x, X(f.t))), `a failure mark at ${f.t} s`);
    }
    for (const r of want.retractions) {
      check(page_.retractions.some(m => near(m.t, r.t) && near(m.x, X(r.t))),
            `a retraction mark at ${r.t} s`);
    }

    await page.screenshot({path: shotPath, fullPage: false});
    check(fs.statSync(shotPath).size > 10000, 'a screenshot was taken');

    // Zoomed in on the first quarter, the script draws the attempts in view at the new scale.
    const zoomed = await page.evaluate(end => {
      window.coplanTimeline.zoom(0, end / 4);
      const svg = document.getElementById('gantt');
      const r = {
        hidden: getComputedStyle(document.getElementById('static')).display === 'none',
        bars: [...svg.querySelectorAll('#dynamic rect.bar')].map(b => +b.getAttribute('data-start')),
      };
      window.coplanTimeline.reset();
      r.back = getComputedStyle(document.getElementById('static')).display !== 'none' &&
               svg.querySelectorAll('#dynamic rect').length === 0;
      return r;
    }, page_.end);
    const inView = want.attempts.filter(a => a.end >= 0 && a.start <= page_.end / 4)
                                .reduce((n, a) => n + a.agents.length, 0);
    check(zoomed.hidden, 'zoomed in, the full-zoom drawing is hidden');
    check(zoomed.bars.length === inView, 'zoomed in: ' + zoomed.bars.length + ' bars vs ' + inView);
    check(zoomed.back, 'the whole run again after reset');
    await page.hover('#static rect.bar');
    const details = await page.$eval('#details', d => d.textContent);
    check(/attempt 1/.test(details) && /trace .* line [0-9]+/.test(details),
          'hovering shows the attempt and its trace line: ' + details);

    // A long run (COPLAN_BIG_REPORT, written by run-browser-test.sh from a generated trace of
    // 100000 events): coarse at full zoom, every attempt in view drawn once zoomed in.
    const big = process.env.COPLAN_BIG_REPORT;
    if (big) {
      const started = Date.now();
      await page.goto('file://' + path.resolve(big), {waitUntil: 'load'});
      const loaded = Date.now() - started;
      const r = await page.evaluate(() => {
        const D = JSON.parse(document.getElementById('timeline-data').textContent);
        const svg = document.getElementById('gantt');
        const out = {
          bars: D.bars.length, lanes: D.rows.length, limit: D.limit,
          coarse: svg.querySelectorAll('#static rect.coarse').length,
          detail: svg.querySelectorAll('#static rect.bar').length,
        };
        const t = performance.now();
        const w = D.end / 400;
        window.coplanTimeline.zoom(D.end / 2, D.end / 2 + w);
        out.zoomMs = performance.now() - t;
        out.zoomed = svg.querySelectorAll('#dynamic rect.bar').length;
        out.inView = D.bars.filter(b => b[2] >= D.end / 2 && b[1] <= D.end / 2 + w).length;
        window.coplanTimeline.reset();
        return out;
      });
      check(r.bars > r.limit, 'the long run has more attempts than the page draws at full zoom');
      check(r.detail === 0 && r.coarse > 0 && r.coarse <= r.lanes * 1000,
            'coarse at full zoom: ' + r.coarse + ' stretches, ' + r.detail + ' bars');
      check(r.zoomed === r.inView && r.zoomed > 0,
            'zoomed in: ' + r.zoomed + ' bars of ' + r.inView + ' in view');
      console.log(`long run: ${r.bars} attempt bars, page loaded in ${loaded} ms, ` +
                  `zoomed in drawn in ${r.zoomMs.toFixed(1)} ms`);
    }
  } finally {
    await browser.close();
  }
  check(errors.length === 0, 'no console errors: ' + errors.join('; '));
  console.log(`${passed} passed, ${failed} failed`);
  process.exit(failed ? 1 : 0);
})().catch(e => {
  console.log('FAILED: ' + (e && e.stack || e));
  console.log(`${passed} passed, ${failed + 1} failed`);
  process.exit(1);
});
