"""Adds up the "N passed, N failed" lines of every test in meson's logs.

A test whose output has no such line counts as one case, passed or failed by
its exit status (a crash before the closing line is a failure); a skipped
test (exit status 77) counts as skipped. scripts/test.sh sets
DT_REQUIRE_TOOLS=1, under which a test whose tool is missing fails instead."""
import json
import re
import sys

LINE = re.compile(r"^(\d+) passed, (\d+) failed(?:, (\d+) skipped)?\s*$", re.M)


def main(paths):
    passed = failed = skipped = 0
    failures = []
    for path in paths:
        with open(path) as log:
            for row in log:
                test = json.loads(row)
                name = test["name"]
                result = test["result"]
                found = LINE.findall(test.get("stdout") or "")
                if found and result in ("OK", "FAIL", "SKIP"):
                    p, f, s = (int(n or 0) for n in found[-1])
                    skipped += s
                    if result == "FAIL" and f == 0:
                        f = 1  # the binary exited non-zero after all its cases
                    passed += p
                    failed += f
                    if f:
                        failures.append(f"{name} ({path})")
                elif result in ("OK", "EXPECTEDFAIL"):
                    passed += 1
                elif result == "SKIP":
                    skipped += 1
                else:
                    failed += 1
                    failures.append(f"{name}: {result} ({path})")
    for failure in failures:
        print("failed:", failure)
    print(f"{passed} passed, {failed} failed" + (f", {skipped} skipped" if skipped else ""))
    return 1 if failed or passed == 0 else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
