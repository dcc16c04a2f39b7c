#!/usr/bin/env bash
# docs/configuration.md ends with the output of `interplay config --markdown`: the reference is
# generated from the one key list, and this test fails when the two drift apart.
set -u
bin="$1"
doc="$(dirname "$0")/../../docs/configuration.md"
marker='<!-- generated: interplay config --markdown -->'
if ! diff <(sed -n "/^$marker\$/,\$p" "$doc" | tail -n +2) <("$bin" config --markdown); then
  echo "FAIL docs/configuration.md is not what 'interplay config --markdown' prints: regenerate its end"
  exit 1
fi
echo "docs/configuration.md matches interplay config --markdown"
