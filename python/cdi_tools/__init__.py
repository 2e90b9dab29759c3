"""cdi_tools: launcher, log reading and reports for cdi (Python side).

Paths are resolved relative to the repository; the generated LCM Python
types live in build/lcmtypes/python and are put on sys.path by `paths`.
"""
