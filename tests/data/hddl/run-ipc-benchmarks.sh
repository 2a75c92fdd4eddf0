#!/bin/bash
# The IPC 2020 total-order benchmarks through the command line, as docs/hddl.md reports them:
#   tests/data/hddl/run-ipc-benchmarks.sh build/tools/coplan/coplan /work/shared/data/hddl/total-order 10 out.csv
# per problem: imported, checked, planned within LIMIT seconds (and the default --max-steps),
# verified, the planning time (wall clock of `coplan plan`) and the reason of a failure.
C=$1; D=$2; LIMIT=$3; OUT=$4
T=$(mktemp -d)
echo "domain,problem,parsed,translated,checked,solved,verified,plan_s,actions,reason" > $OUT
for dom in $(ls $D); do
  [ -f $D/$dom/domain.hddl ] || continue
  for p in $(ls $D/$dom | grep "\.hddl$" | grep -v "^domain.hddl$" | sort); do
    P=$D/$dom/$p
    parsed=0; translated=0; checked=0; solved=0; verified=0; secs=""; n=""; reason=""
    $C import-hddl $D/$dom/domain.hddl $P -o $T/x.task 2> $T/imp.err
    rc=$?
    if [ $rc -eq 0 ]; then parsed=1; translated=1
      if $C check --no-lints $T/x.task > /dev/null 2> $T/chk.err; then checked=1; else reason="check: $(grep -m1 error $T/chk.err)"; fi
    else
      grep -q "E090[1-2]\|E0003" $T/imp.err || parsed=1
      reason="import: $(grep -m1 error $T/imp.err)"
    fi
    if [ $checked -eq 1 ]; then
      s=$(date +%s.%N)
      timeout $LIMIT $C plan $D/$dom/domain.hddl $P --format ipc > $T/plan.txt 2> $T/plan.err
      rc=$?
      e=$(date +%s.%N)
      secs=$(echo "$e - $s" | bc)
      if [ $rc -eq 0 ]; then solved=1
        n=$(awk '/^==>/{f=1;next} /^root/{exit} f{c++} END{print c+0}' $T/plan.txt)
        if $C verify $D/$dom/domain.hddl $P $T/plan.txt > /dev/null 2> $T/ver.err; then verified=1; else reason="verify: $(grep -m1 error $T/ver.err)"; fi
      elif [ $rc -eq 124 ]; then reason="time limit ${LIMIT}s"
      else reason="plan rc=$rc: $(grep -m1 error $T/plan.err)"; fi
    fi
    reason=$(echo "$reason" | tr ',' ';' | cut -c1-160)
    echo "$dom,$p,$parsed,$translated,$checked,$solved,$verified,$secs,$n,$reason" >> $OUT
  done
done
rm -rf $T
