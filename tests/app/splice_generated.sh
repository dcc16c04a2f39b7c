#!/usr/bin/env bash
# The docs' generated tables equal the files the experiments wrote (scripts/splice-generated
# --check README.md docs/results.md), and the checker itself catches a table edited by hand, a
# missing source, an unclosed block and a file with no block.
set -u
cd "$(dirname "$0")/../.."
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
source tests/app/lib.sh
fails=0
scripts/splice-generated --check README.md docs/results.md >"$tmp/docs.err" 2>&1
check "README.md and docs/results.md hold their generated tables verbatim" [ $? -eq 0 ]
cat "$tmp/docs.err"
printf '| a | b |\n|---|---|\n| 1 | 2 |\n' >"$tmp/table.md"
printf 'text\n<!-- generated from %s: scripts/splice-generated writes it, do not edit -->\n| a | b |\n|---|---|\n| 1 | 3 |\n<!-- end generated -->\nmore\n' "$tmp/table.md" >"$tmp/doc.md"
scripts/splice-generated --check "$tmp/doc.md" 2>"$tmp/err"
check "--check: a table edited by hand fails" [ $? -eq 1 ]
check "  and the difference is shown" grep -q '^> | 1 | 2 |$' "$tmp/err"
scripts/splice-generated "$tmp/doc.md" >/dev/null
check "splicing writes the source's text into the block" grep -qx '| 1 | 2 |' "$tmp/doc.md"
check "  and keeps the text around it" [ "$(head -n 1 "$tmp/doc.md")$(tail -n 1 "$tmp/doc.md")" = textmore ]
scripts/splice-generated --check "$tmp/doc.md"
check "  after which --check passes" [ $? -eq 0 ]
printf '<!-- generated from %s: x -->\n<!-- end generated -->\n' "$tmp/none.md" >"$tmp/missing.md"
scripts/splice-generated --check "$tmp/missing.md" 2>"$tmp/err"
check "a block whose source does not exist fails, naming it" grep -q "missing.md:1: the block names $tmp/none.md, which does not exist" "$tmp/err"
printf '<!-- generated from %s: x -->\nold\n' "$tmp/table.md" >"$tmp/open.md"
scripts/splice-generated "$tmp/open.md" 2>"$tmp/err"
check "an unclosed block fails" grep -q "open.md:1: the block from $tmp/table.md is not closed" "$tmp/err"
check "  and the file is left as it was" grep -qx old "$tmp/open.md"
echo plain >"$tmp/plain.md"
scripts/splice-generated --check "$tmp/plain.md" 2>"$tmp/err"
check "a file with no block fails" grep -q "no generated block" "$tmp/err"
[ "$fails" -eq 0 ] && echo PASS || exit 1
