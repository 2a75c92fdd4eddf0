#!/bin/sh
# Transcript tests of `coplan lsp --input-style=delimited`: each NAME.input holds the client's
# messages separated by `---` lines; the server's output must equal NAME.expected once the
# source directory is replaced by @SRC@ (in the input, @SRC@ stands for the source directory, so
# that a transcript can open the test data next to it). With --update the expected files are
# rewritten.
#   run-transcripts.sh COPLAN_BINARY SOURCE_DIR [--update]
set -u
coplan=$1
src=$2
update=${3:-}
dir=$(dirname "$0")
status=0
for input in "$dir"/*.input; do
  name=$(basename "$input" .input)
  expected="$dir/$name.expected"
  actual=$(mktemp)
  sed "s#@SRC@#$src#g" "$input" | "$coplan" lsp --input-style=delimited --index=sync |
    sed "s#$src#@SRC@#g" > "$actual"
  code=$?
  if [ "$update" = "--update" ]; then
    cp "$actual" "$expected"
  elif ! diff -u "$expected" "$actual"; then
    echo "FAIL: $name" >&2
    status=1
  else
    echo "ok: $name"
  fi
  rm -f "$actual"
done
exit $status
