#!/usr/bin/env bash
# Runs tools/check_readme_numbers.py (the READMEs' quoted numbers against results/) with
# a Python that has numpy: $GALLOP_PYTHON, else /usr/bin/python3, python3, python.
# Exit 77 (CTest: skipped) with a message when there is none.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
for py in ${GALLOP_PYTHON:-} /usr/bin/python3 python3 python; do
  if command -v "$py" >/dev/null 2>&1 && "$py" -c "import numpy" >/dev/null 2>&1; then
    exec "$py" "$here/check_readme_numbers.py" "$@"
  fi
done
echo "check_readme_numbers: skipped: no Python with numpy found (tried \$GALLOP_PYTHON, /usr/bin/python3, python3, python)" >&2
exit 77
