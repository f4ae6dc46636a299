import sys
from pathlib import Path

# the tests import the helper module plants.py beside them
sys.path.insert(0, str(Path(__file__).resolve().parent))
