"""Tests of planetary_monitor.fleet; a package, so that its conftest.py does not shadow
test/conftest.py (which test modules import from)."""
