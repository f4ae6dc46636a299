import sys
from pathlib import Path

import pytest

# the tests import the helper module plants.py beside them
sys.path.insert(0, str(Path(__file__).resolve().parent))


@pytest.fixture(autouse=True)
def _domain_leases():
    """The domain ids a test leases (``launching.domain_id``) are released when it ends, after
    its other fixtures (set up after this one, so torn down before it)."""
    import launching
    launching.begin_test()
    yield
    launching.end_test()
