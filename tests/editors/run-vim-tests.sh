#!/usr/bin/env bash
# Tests of editors/vim with Vim and with Neovim, whichever can be had (as root, a missing one is
# installed with apt-get):
# - the syntax file loads without errors and the VS Code grammar's scope assertions hold for it
#   (tests/editors/vim/check.vim), re-indenting every .task file of the repository leaves it as
#   it is, and the filetype plugin's settings are in place;
# - with Neovim, lua/coplan/lsp.lua attaches coplan buffers to `coplan lsp` (stubbed, then over
#   stdio with a fake server when python3 is there).
# - given a coplan binary (run-vim-tests.sh [COPLAN]), `:compiler coplan` fills the quickfix list
#   from `coplan check` and gq formats through `coplan fmt -` (tests/editors/vim/compiler.vim).
# Runs from any directory. Exit 77 means skipped: neither vim nor nvim is there.
set -uo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
repo="$(cd "$here/../.." && pwd)"
quoted="${repo//\'/\'\'}"
coplan="${1:-}"
coplan_quoted="${coplan//\'/\'\'}"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT

if ! command -v vim >/dev/null 2>&1 || ! command -v nvim >/dev/null 2>&1; then
  if [ "$(id -u)" = 0 ] && command -v apt-get >/dev/null 2>&1; then
    missing=()
    command -v vim >/dev/null 2>&1 || missing+=(vim)
    command -v nvim >/dev/null 2>&1 || missing+=(neovim)
    echo "installing ${missing[*]} with apt-get" >&2
    export DEBIAN_FRONTEND=noninteractive
    apt-get install -y "${missing[@]}" >&2 \
      || { apt-get update >&2 && apt-get install -y "${missing[@]}" >&2; } \
      || echo "could not install ${missing[*]}; testing with what is there" >&2
  fi
fi

ran=0
status=0

# run NAME REPORT COMMAND...: runs an editor check and shows its report.
run() {
  local name="$1" report="$2"
  shift 2
  echo "== $name"
  if timeout 300 "$@" </dev/null; then
    cat "$report" 2>/dev/null
  else
    cat "$report" 2>/dev/null || echo "$name: no report (the editor failed before writing one)"
    echo "$name: FAILED"
    status=1
  fi
  ran=1
}

if command -v vim >/dev/null 2>&1; then
  # The syntax file alone, as a user would load it.
  run "vim: syntax loads" /dev/null \
    vim -Nu NONE -i NONE -es -c "set rtp+=$repo/editors/vim" -c 'syntax on' \
      -c "e $repo/domains/stool/stool.task" -c 'if &ft !=# "coplan" | cquit! | endif' -c 'qa!'
  run "vim: syntax, indent and settings" "$work/vim.txt" \
    vim -Nu NONE -i NONE -es -c "let g:repo = '$quoted' | let g:report = '$work/vim.txt'" \
      -S "$here/vim/check.vim"
  if [ -n "$coplan" ]; then
    run "vim: compiler and formatprg" "$work/vim-compiler.txt" \
      vim -Nu NONE -i NONE -es -c "let g:repo = '$quoted' | let g:report = '$work/vim-compiler.txt' | let g:coplan_command = '$coplan_quoted'" \
        -S "$here/vim/compiler.vim"
  fi
fi

if command -v nvim >/dev/null 2>&1; then
  if [ -n "$coplan" ]; then
    run "neovim: compiler and formatprg" "$work/nvim-compiler.txt" \
      nvim --headless -u NONE -i NONE -c "let g:repo = '$quoted' | let g:report = '$work/nvim-compiler.txt' | let g:coplan_command = '$coplan_quoted'" \
        -S "$here/vim/compiler.vim"
  fi
  run "neovim: syntax, indent and settings" "$work/nvim.txt" \
    nvim --headless -u NONE -i NONE -c "let g:repo = '$quoted' | let g:report = '$work/nvim.txt'" \
      -S "$here/vim/check.vim"
  run "neovim: language client" "$work/lsp.txt" \
    nvim --headless -u NONE -i NONE -c "let g:repo = '$quoted' | let g:report = '$work/lsp.txt'" \
      -c "luafile $here/vim/lsp_test.lua"
fi

if [ "$ran" = 0 ]; then
  echo "SKIP: neither vim nor nvim is installed" >&2
  exit 77
fi
exit "$status"
