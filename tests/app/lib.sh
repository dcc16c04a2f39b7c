# Shared by the test scripts (source it; the script sets fails=0 and exits non-zero when fails > 0).

# check NAME CONDITION...: runs the condition, prints ok or FAIL with the name, counts failures.
check() {
  local name="$1"
  shift
  if "$@"; then echo "ok   $name"; else echo "FAIL $name"; fails=$((fails + 1)); fi
}

# docs_hold_blocks DIR DOC:NAME...: each DOC has a block generated from DIR/NAME.md, and every block
# of README.md and docs/results.md holds its file verbatim (scripts/splice-generated --check).
docs_hold_blocks() {
  local dir="$1" pair
  shift
  for pair in "$@"; do
    check "${pair%%:*} has a block generated from $dir/${pair#*:}.md" grep -qF "<!-- generated from $dir/${pair#*:}.md: " "${pair%%:*}"
  done
  check "each block of README.md and docs/results.md holds its file verbatim (scripts/splice-generated rewrites them)" \
    scripts/splice-generated --check README.md docs/results.md
}
