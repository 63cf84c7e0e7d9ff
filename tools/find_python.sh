#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# Print the path of a Python >= 3.12 interpreter that actually runs, or explain what to install.
# Order: $PYTHON, python3.12/python3.13 on PATH (only if they run: pyenv shims may not),
# then pyenv's versions folder.
set -u
ok() { "$1" -c 'import sys; sys.exit(0 if sys.version_info >= (3, 12) else 1)' >/dev/null 2>&1; }

if [ -n "${PYTHON:-}" ]; then
  if ok "$PYTHON"; then command -v "$PYTHON" || echo "$PYTHON"; exit 0; fi
  echo "error: PYTHON=$PYTHON is not a working Python >= 3.12" >&2; exit 1
fi
for cand in python3.12 python3.13 python3; do
  if command -v "$cand" >/dev/null 2>&1 && ok "$cand"; then command -v "$cand"; exit 0; fi
done
roots=""
command -v pyenv >/dev/null 2>&1 && roots="$(pyenv root 2>/dev/null)"
roots="$roots ${PYENV_ROOT:-} $HOME/.pyenv"
for root in $roots; do
  for v in $(ls -d "$root"/versions/3.12* "$root"/versions/3.13* 2>/dev/null | sort -V); do
    if [ -x "$v/bin/python3" ] && ok "$v/bin/python3"; then echo "$v/bin/python3"; exit 0; fi
  done
done
cat >&2 <<MSG
error: no Python >= 3.12 found (dolfinx 0.11 wheels need it).
  Tried: \$PYTHON, python3.12, python3.13, python3 on PATH, and pyenv's versions folder.
  Install one, e.g. 'pyenv install 3.12', 'apt-get install python3.12 python3.12-venv'
  (Debian 13+), or conda; then run again, or point PYTHON=/path/to/python3.12 at it.
MSG
exit 1
