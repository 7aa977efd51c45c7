#!/usr/bin/env bash
# expect_cli.sh RC REGEX -- COMMAND...: runs COMMAND, passes when it exits with RC and its combined output
# matches the extended regular expression REGEX.
set -u
want_rc=$1; regex=$2; shift 3
out=$("$@" 2>&1); rc=$?
if [ "$rc" -ne "$want_rc" ]; then
  printf 'exit code %s, expected %s; output:\n%s\n' "$rc" "$want_rc" "$out"; exit 1
fi
if ! grep -Eq -- "$regex" <<<"$out"; then
  printf 'output does not match /%s/:\n%s\n' "$regex" "$out"; exit 1
fi
echo "ok: exit $rc, output matches /$regex/"
