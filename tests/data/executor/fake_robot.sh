#!/usr/bin/env bash
# A tiny process backend for tests. Mode (first argument):
#   ok        every operator succeeds at once (a pass once it is released)
#   crash     exits with status 3 on the first start
#   garbage   answers the first start with a line that is not JSON
#   unknown   fails every operator with reason "unknown-operator"
# A pass (its agents include the human) waits for the person: the program's person pulls at
# once ({"type":"force",...}) and the pass is done when the executor answers with
# {"type":"release",...}. It says ready first, as every process backend must (docs/backends.md).
mode="${1:-ok}"
echo '{"type":"ready","protocol":1}'
while IFS= read -r line; do
  case "$line" in
    *'"type":"shutdown"'*) exit 0 ;;
    *'"type":"release"'*)
      op=$(sed -E 's/.*"op":([0-9]+).*/\1/' <<<"$line")
      attempt=$(sed -E 's/.*"attempt":([0-9]+).*/\1/' <<<"$line")
      echo "{\"type\":\"done\",\"op\":$op,\"attempt\":$attempt,\"ok\":true}" ;;
    *'"type":"start"'*)
      op=$(sed -E 's/.*"op":([0-9]+).*/\1/' <<<"$line")
      attempt=$(sed -E 's/.*"attempt":([0-9]+).*/\1/' <<<"$line")
      case "$mode:$line" in
        ok:*',"human"]'*'"operator":"pass"'*)
          arm=$(sed -E 's/.*"agents":\["([^"]+)".*/\1/' <<<"$line")
          echo "{\"type\":\"force\",\"agent\":\"$arm\",\"pattern\":\"release\"}" ;;
        ok:*) echo "{\"type\":\"done\",\"op\":$op,\"attempt\":$attempt,\"ok\":true}" ;;
        crash:*) exit 3 ;;
        garbage:*) echo "this is not json" ;;
        unknown:*) echo "{\"type\":\"done\",\"op\":$op,\"attempt\":$attempt,\"ok\":false,\"reason\":\"unknown-operator\"}" ;;
      esac ;;
  esac
done
