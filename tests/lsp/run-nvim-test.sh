#!/bin/sh
# Runs the Neovim client tests against a coplan binary; exits 77 (skipped) without nvim.
#   run-nvim-test.sh COPLAN_BINARY
command -v nvim >/dev/null 2>&1 || { echo "nvim is not installed: skipped"; exit 77; }
dir=$(cd "$(dirname "$0")" && pwd)
status=0
COPLAN_BINARY=$1 COPLAN_TEST_FILE=$dir/nvim_broken.task \
  timeout 120 nvim --headless --clean -c "luafile $dir/nvim_client.lua" < /dev/null || status=1
for test in imports workspace features; do
  COPLAN_BINARY=$1 COPLAN_TEST_DIR=$dir \
    timeout 120 nvim --headless --clean -c "luafile $dir/nvim_$test.lua" < /dev/null || status=1
done
exit $status
