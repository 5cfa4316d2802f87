#!/bin/sh
# expect_exit.sh CODE REGEX COMMAND ARGS...: runs the command, passes if its exit status is
# CODE and its output (stdout and stderr together) matches the extended regex REGEX.
code=$1
regex=$2
shift 2
out=$("$@" 2>&1)
rc=$?
if [ "$rc" -ne "$code" ]; then
  printf 'expected exit status %s, got %s from: %s\n%s\n' "$code" "$rc" "$*" "$out"
  exit 1
fi
if ! printf '%s\n' "$out" | grep -Eq -- "$regex"; then
  printf 'output of %s does not match /%s/:\n%s\n' "$*" "$regex" "$out"
  exit 1
fi
exit 0
