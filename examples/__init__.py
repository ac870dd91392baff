"""The bundled part scripts (run by ``parasurf gallery``); shipped in the wheel as ``parasurf.examples``."""
