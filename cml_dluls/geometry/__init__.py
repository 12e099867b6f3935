"""geometry layer (see cml_dluls/__init__.py)."""
