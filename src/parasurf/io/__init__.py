"""Files: whole-or-nothing writing (atomic), STEP, meshes (STL, glTF) and the public ``export_*``."""
