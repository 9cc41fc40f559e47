#!/usr/bin/env python3
"""Fails unless every symbol the shared library exports starts with coil_.

libcoil is built with hidden visibility; only declarations marked COIL_API
in include/coil/ are exported. Usage: check_exports.py LIBCOIL_SO [NM]"""
import subprocess
import sys

lib = sys.argv[1]
nm = sys.argv[2] if len(sys.argv) > 2 else 'nm'
out = subprocess.run([nm, '-D', '--defined-only', lib], check=True, capture_output=True, text=True).stdout
names = [line.split()[-1] for line in out.splitlines() if len(line.split()) >= 3]
bad = [n for n in names if not n.startswith('coil_')]
functions = [line.split()[-1] for line in out.splitlines() if len(line.split()) >= 3 and line.split()[1] == 'T']
if not functions:
    print('no exported functions found in %s' % lib)
    sys.exit(1)
for n in bad:
    print('exported without the coil_ prefix: %s' % n)
print('%d exported functions, %d symbols without coil_' % (len(functions), len(bad)))
sys.exit(1 if bad else 0)
