#!/usr/bin/env bash
# Process backends that misbehave, for tests (tests/unit/gtest_backend_hostile.cpp). Mode (first
# argument):
#   close-stdout  says ready, closes its stdout and keeps running
#   orphan        says ready, starts a child that keeps stdout open, and exits 0
#   no-read       says ready, reads one line, then never reads again while it fails operator 0
#                 over and over (so the executor keeps writing starts to it)
#   crash         says ready, completes the first operator, then is killed by SIGKILL
#   partial       says ready and, on the first start, writes half a message and exits 0
#   early-exit    says ready and exits 0 at once
#   huge-line     says ready and, on the first start, writes a line of 64 MiB
#   never-ready   runs and reads, but never says ready
#   slow-ready    says ready after 1.9 s, then completes every operator
#   silent        says ready, then reads everything and answers nothing
#   stubborn      says ready, completes every operator, ignores shutdown and SIGTERM
mode="${1:-silent}"
ready() { echo '{"type":"ready","protocol":1}'; }
field() { sed -E "s/.*\"$1\":([0-9]+).*/\\1/" <<<"$2"; }
done_ok() { echo "{\"type\":\"done\",\"op\":$(field op "$1"),\"attempt\":$(field attempt "$1"),\"ok\":true}"; }
case "$mode" in
  close-stdout)
    ready
    exec 1>&-
    exec sleep 60 ;;
  orphan)
    ready
    sleep 60 &
    exit 0 ;;
  no-read)
    ready
    read -r line
    i=1
    while [ "$i" -le 40000 ]; do
      echo "{\"type\":\"done\",\"op\":0,\"attempt\":$i,\"ok\":false,\"reason\":\"grasp-lost\"}"
      i=$((i + 1))
    done
    exec sleep 60 ;;
  crash)
    ready
    read -r line
    done_ok "$line"
    read -r line
    kill -KILL $$ ;;
  partial)
    ready
    read -r line
    printf '{"type":"done","op":'
    exit 0 ;;
  early-exit)
    ready
    exit 0 ;;
  huge-line)
    ready
    read -r line
    head -c 67108864 /dev/zero | tr '\0' 'x'
    echo
    exec sleep 60 ;;
  never-ready)
    exec sleep 60 ;;
  slow-ready)
    sleep 1.9
    ready
    while IFS= read -r line; do
      case "$line" in
        *'"type":"shutdown"'*) exit 0 ;;
        *'"type":"start"'*) done_ok "$line" ;;
      esac
    done ;;
  silent)
    ready
    while IFS= read -r line; do :; done ;;
  stubborn)
    trap '' TERM
    ready
    while IFS= read -r line; do
      case "$line" in
        *'"type":"start"'*) done_ok "$line" ;;
      esac
    done
    exec sleep 60 ;;
esac
