#!/bin/sh
# The Debian package, built for real from the build tree (`cpack -G DEB`) into a scratch folder:
# its control fields (Depends computed by dpkg-shlibdeps), its files (everything under /usr:
# the stripped binary, the standard library, the example domains, the docs and error pages, the
# man pages and the shell completions), and the binary extracted from it (`dpkg -x`) checking
# and planning a shipped domain with the standard library it finds next to itself.
# Usage: run-deb-test.sh BUILD_DIR. Exit 77 (skipped) without cpack, dpkg-deb or dpkg-shlibdeps.
set -eu
build=$1
for tool in cpack dpkg-deb dpkg-shlibdeps; do
  command -v "$tool" >/dev/null 2>&1 || { echo "skipped: no $tool"; exit 77; }
done
scratch=$(mktemp -d "${TMPDIR:-/tmp}/coplan-deb-test.XXXXXX")
trap 'rm -rf "$scratch"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }

cpack -G DEB --config "$build/CPackConfig.cmake" -B "$scratch/out" >"$scratch/cpack.log" 2>&1 ||
  { cat "$scratch/cpack.log" >&2; fail "cpack -G DEB failed"; }
set -- "$scratch"/out/coplan_*.deb
[ -f "$1" ] || fail "no coplan_*.deb in $(ls "$scratch/out")"
deb=$1
echo "package: $(basename "$deb") ($(wc -c <"$deb") bytes)"

dpkg-deb -I "$deb" >"$scratch/info"
field() { sed -n "s/^ $1: //p" "$scratch/info"; }
[ "$(field Package)" = coplan ] || fail "Package is '$(field Package)'"
[ -n "$(field Version)" ] || fail "no Version"
[ "$(field Architecture)" = "$(dpkg --print-architecture)" ] || fail "Architecture is '$(field Architecture)'"
[ -n "$(field Maintainer)" ] || fail "no Maintainer"
depends=$(field Depends)
echo "Depends: $depends"
case "$depends" in *libc6*) ;; *) fail "Depends does not name libc6 (dpkg-shlibdeps did not run): '$depends'" ;; esac
case "$depends" in *libstdc++6*) ;; *) fail "Depends does not name libstdc++6: '$depends'" ;; esac

dpkg-deb -c "$deb" | awk '{print $6}' >"$scratch/files"
outside=$(grep -v '^\./usr/' "$scratch/files" | grep -v '^\./$' || true)
[ -z "$outside" ] || fail "files outside /usr: $outside"
for f in ./usr/bin/coplan \
         ./usr/share/coplan/stdlib/agents.task \
         ./usr/share/coplan/stdlib/baxter.task \
         ./usr/share/coplan/domains/stool/stool.task \
         ./usr/share/coplan/domains/blocks/blocks.task \
         ./usr/share/doc/coplan/README.md \
         ./usr/share/doc/coplan/language.md \
         ./usr/share/doc/coplan/errors/E0102.md \
         ./usr/share/man/man1/coplan.1.gz \
         ./usr/share/man/man1/coplan-check.1.gz \
         ./usr/share/bash-completion/completions/coplan \
         ./usr/share/zsh/vendor-completions/_coplan \
         ./usr/share/fish/vendor_completions.d/coplan.fish; do
  grep -qx "$f" "$scratch/files" || fail "the package has no $f"
done
if grep -q "$build" "$scratch/files"; then fail "the package holds paths of the build tree"; fi
# Manual pages are compressed (Debian policy 12.1) and readable as such.
if grep -E '^\./usr/share/man/man1/.*\.1$' "$scratch/files"; then fail "uncompressed man pages"; fi
# The long description's lines fit 80 columns.
long=$(dpkg-deb -f "$deb" Description | awk 'length($0) > 80')
[ -z "$long" ] || fail "description lines over 80 columns: $long"

dpkg -x "$deb" "$scratch/root"
bin=$scratch/root/usr/bin/coplan
if command -v file >/dev/null 2>&1; then
  file "$bin" | grep -q 'not stripped' && fail "the binary is not stripped"
fi
# The extracted binary finds its standard library and docs next to itself, not in the source
# or build tree.
unset COPLAN_STDLIB
share=$scratch/root/usr/share/coplan
"$bin" check "$share/domains/stool/test1_case1.task" >"$scratch/check.out" 2>&1 ||
  { cat "$scratch/check.out" >&2; fail "coplan check of the shipped stool problem failed"; }
"$bin" plan "$share/domains/stool/test1_case1.task" >"$scratch/plan.out" 2>&1 ||
  { cat "$scratch/plan.out" >&2; fail "coplan plan of the shipped stool problem failed"; }
[ -s "$scratch/plan.out" ] || fail "coplan plan printed nothing"
"$bin" check "$share/domains/blocks/sussman.task" >"$scratch/blocks.out" 2>&1 ||
  { cat "$scratch/blocks.out" >&2; fail "coplan check of the shipped blocks problem failed"; }
"$bin" explain E0102 >"$scratch/explain.out" 2>&1 || fail "coplan explain E0102 failed"
zcat "$scratch/root/usr/share/man/man1/coplan-check.1.gz" | grep -q '^\.TH' ||
  fail "coplan-check.1.gz is not a manual page"
printf 'import "std/agents";\nkind K : Agent2;\n' >"$scratch/bad.task"
if "$bin" check "$scratch/bad.task" >"$scratch/bad.out" 2>&1; then fail "a bad file checked clean"; fi
grep -q "share/coplan/stdlib" "$scratch/bad.out" && fail "the standard library is reported missing"
grep -q "E0102" "$scratch/bad.out" || { cat "$scratch/bad.out" >&2; fail "no E0102 for the bad file"; }
echo "ok: $(grep -c . "$scratch/files") entries; check, plan and explain run from the package"
