"""Developer scripts (not part of the plugin zip): `python -m scripts.demo OUT_DIR`."""
