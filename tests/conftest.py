"""Makes the reference implementations in ``oracles.py`` importable from every test module,
whatever pytest's import mode (``--import-mode=importlib`` does not put tests/ on sys.path)."""

import sys
from pathlib import Path

_HERE = str(Path(__file__).resolve().parent)
if _HERE not in sys.path:
    sys.path.insert(0, _HERE)
