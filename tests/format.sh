#!/usr/bin/env bash
# Every C++ file of src, include, tests and bench follows .clang-format: clang-format-14 would
# change none of them. A file it would change is named, with the command that formats it.
# Usage: format.sh ROOT
set -u
root=$1
tool=$(command -v clang-format-14 || true)
if [ -z "$tool" ]; then
  echo "SKIP: clang-format-14 is not installed (apt-get install clang-format-14)"
  exit 77
fi
cd "$root" || exit 1
failures=0
checked=0
while IFS= read -r file; do
  checked=$((checked + 1))
  if ! "$tool" --dry-run --Werror "$file" >/dev/null 2>&1; then
    echo "FAIL: $file is not formatted: clang-format-14 -i $file"
    failures=$((failures + 1))
  fi
done < <(find src include tests bench -name '*.cpp' -o -name '*.hpp' | sort)
echo "format: $checked files checked, $failures not formatted"
[ "$checked" -gt 50 ] && [ "$failures" -eq 0 ]
