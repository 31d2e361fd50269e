#!/usr/bin/env python3
"""Wraps each IDL file from `rosidl translate` in an include guard, in place.

rosidl's IDL files have none (ROS 2's own generators parse each file once), but fastddsgen
runs them through the C preprocessor, where a type included twice (rmw_dds_common's
ParticipantEntitiesInfo includes Gid directly and through NodeEntitiesInfo) is defined
twice. The definitions themselves are left as ROS 2's adapter wrote them.

usage: guard_idl.py FILE.idl...
"""
import pathlib
import re
import sys

for name in sys.argv[1:]:
    path = pathlib.Path(name)
    text = path.read_text()
    if text.startswith("#ifndef"):
        continue
    guard = re.sub(r"\W", "_", "/".join(path.parts[-3:])).upper()  # PKG_MSG_TYPE_IDL
    path.write_text(f"#ifndef {guard}\n#define {guard}\n{text}#endif  // {guard}\n")
