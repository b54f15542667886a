"""Adds up the "N passed, N failed" lines of every test in meson's logs.

A test whose output has no such line counts as one case, passed or failed by
its exit status (a crash before the closing line is a failure)."""
import json
import re
import sys

LINE = re.compile(r"^(\d+) passed, (\d+) failed\s*$", re.M)


def main(paths):
    passed = failed = 0
    failures = []
    for path in paths:
        with open(path) as log:
            for row in log:
                test = json.loads(row)
                name = test["name"]
                result = test["result"]
                found = LINE.findall(test.get("stdout") or "")
                if found and result in ("OK", "FAIL"):
                    p, f = map(int, found[-1])
                    if result == "FAIL" and f == 0:
                        f = 1  # the binary exited non-zero after all its cases
                    passed += p
                    failed += f
                    if f:
                        failures.append(f"{name} ({path})")
                elif result in ("OK", "EXPECTEDFAIL"):
                    passed += 1
                elif result == "SKIP":
                    continue
                else:
                    failed += 1
                    failures.append(f"{name}: {result} ({path})")
    for failure in failures:
        print("failed:", failure)
    print(f"{passed} passed, {failed} failed")
    return 1 if failed or passed == 0 else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
