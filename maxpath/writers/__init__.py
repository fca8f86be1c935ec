"""Writers: the only modules that touch USD (pxr) or glTF. Chosen by extension in bake.py."""
