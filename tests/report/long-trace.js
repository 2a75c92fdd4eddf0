// Prints a long trace: the header of TRACE.jsonl, then about N events of its agents, operators
// one after the other on each agent with a failure now and then, and the summary.
// Usage: node long-trace.js TRACE.jsonl N
'use strict';
const fs = require('fs');
const [file, count] = process.argv.slice(2);
const header = fs.readFileSync(file, 'utf8').split('\n')[0];
const agents = JSON.parse(header).plan.agents.map(a => a.name);
const out = [header];
const free = agents.map(() => 0), busy = agents.map(() => 0);
let seed = 1;
const random = () => (seed = (seed * 1103515245 + 12345) % 2147483648) / 2147483648;
let attempts = 0, failures = 0;
for (let op = 0; out.length < +count; ++op) {
  const a = op % agents.length, label = `work(${agents[a]}, p${op})`;
  const start = free[a], end = +(start + 0.5 + 3 * random()).toFixed(6);
  const fails = random() < 0.1;
  out.push(JSON.stringify({t: start, event: 'operator_started', op, label, agents: [agents[a]], attempt: 1}));
  out.push(JSON.stringify({t: start, event: 'agent_busy', agent: agents[a], op}));
  out.push(JSON.stringify({t: end, event: 'agent_free', agent: agents[a]}));
  out.push(JSON.stringify(fails
    ? {t: end, event: 'operator_failed', op, label, attempt: 1, reason: 'grasp-failed', failures: 1, max_attempts: 1}
    : {t: end, event: 'operator_succeeded', op, label, attempt: 1}));
  free[a] = end;
  busy[a] += end - start;
  ++attempts;
  if (fails) ++failures;
}
const makespan = Math.max(...free);
const utilisation = {};
agents.forEach((a, i) => { utilisation[a] = busy[i] / makespan; });
out.push(JSON.stringify({t: makespan, event: 'summary', status: 'completed', makespan, utilisation,
  operators_done: attempts - failures, attempts, failures, retractions: 0, replans: 0, human_idle: 0}));
process.stdout.write(out.join('\n') + '\n');
