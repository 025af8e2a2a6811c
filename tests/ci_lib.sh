# Sourced by the tests' scripts: one rule for what a missing part means, as tests/dem_path.h's
# inCi() for the C++ tests. CI is set (to anything but "", "0" or "false") where CI runs, and CI
# always has every part (the shared DEMs, redis-server, GRASS): there a missing one fails the
# test. Elsewhere the test is skipped, saying what is missing: exit 77, which ctest reports as
# Skipped (SKIP_RETURN_CODE 77), never as Passed.
in_ci() {
  case "${CI:-}" in "" | 0 | false) return 1 ;; *) return 0 ;; esac
}

# missing WHAT: ends the test for a missing part, as the rule above says.
missing() {
  if in_ci; then
    echo "FAIL: $1 missing (CI is set, and CI always has it)"
    exit 1
  fi
  echo "skipped: $1 missing (skipped outside CI)"
  exit 77
}
