#!/usr/bin/env python3
# Whether ctest runs every Catch2 case: for each test program of a build (tests/*_tests), the
# names it lists (--list-test-names-only, hidden [.] cases too) against the ctest tests named
# "<program>:<case>". Prints the counts per program and every case ctest lacks, and the programs
# ctest holds only a placeholder of ("<program>_NOT_BUILT-..." : never built); exit 1 if any.
#   python3 scripts/check_test_discovery.py [build/default [path/to/ctest]]
import json, os, subprocess, sys

build = sys.argv[1] if len(sys.argv) > 1 else 'build/default'
ctest = sys.argv[2] if len(sys.argv) > 2 else 'ctest'
shown = json.loads(subprocess.run([ctest, '--test-dir', build, '--show-only=json-v1'],
                                  capture_output=True, text=True, check=True).stdout)
in_ctest = [t['name'] for t in shown['tests']]
tests_dir = os.path.join(build, 'tests')
missing_total = 0
for program in sorted(os.listdir(tests_dir)):
    path = os.path.join(tests_dir, program)
    if not program.endswith('_tests') or not os.access(path, os.X_OK) or os.path.isdir(path):
        continue
    listed = subprocess.run([path, '[.],*', '--list-test-names-only'], capture_output=True, text=True).stdout
    cases = [line for line in listed.splitlines() if line.strip()]
    # "<program>: <case>" as written; CMake's custom command may drop the space.
    found = {n.split(':', 1)[1].lstrip() for n in in_ctest if n.split(':', 1)[0] == program}
    missing = [c for c in cases if c not in found]
    missing_total += len(missing)
    print(f'{program}: {len(cases)} cases, {len(found)} in ctest' + (f', missing {len(missing)}' if missing else ''))
    for c in missing:
        print(f'  not in ctest: {c}')
not_built = [n for n in in_ctest if '_NOT_BUILT' in n]
for n in not_built:
    print(f'not built, so none of its cases is in ctest: {n}')
sys.exit(1 if missing_total or not_built else 0)
