#!/usr/bin/env python3
"""Checks that every IDL struct under idl/ has the fields, in order and with the types, of
its ROS 2 message definition: the standard ones from test/data/ros2_msgs (ROS 2's
definitions), ours from idl/zenith_msgs/ros2/msg (the package we ship). Also checks the
DDS naming (pkg::msg::dds_::Type_) and that every struct is @final.

usage: check_ros2_layout.py IDL_DIR ROS2_REFERENCE_DIR
"""
import pathlib
import re
import sys

PRIMITIVES = {"double": "float64", "float": "float32", "boolean": "bool", "octet": "uint8", "string": "string",
              "int8": "int8", "uint8": "uint8", "int16": "int16", "uint16": "uint16", "int32": "int32",
              "uint32": "uint32", "int64": "int64", "uint64": "uint64"}


# IDL 4.2 keywords (case-insensitive): a field with one of these names is legal in a .msg
# and for Cyclone's idlc, but strict IDL compilers (fastddsgen, rtiddsgen) refuse the file.
IDL_KEYWORDS = set("""abstract any alias attribute bitfield bitmask bitset boolean case char
component connector const consumes context custom default double exception emits enum
eventtype factory false finder fixed float getraises getter home import in inout interface
local long manages map mirrorport module multiple native object octet oneway out primarykey
private port porttype provides public publishes raises readonly setraises setter sequence
short string struct supports switch true truncatable typedef typeid typename typeprefix
unsigned union uses valuebase valuetype void wchar wstring int8 uint8 int16 int32 int64
uint16 uint32 uint64""".split())


def idl_structs(idl_dir):
    structs = {}
    for path in sorted(pathlib.Path(idl_dir).rglob("*.idl")):
        text = re.sub(r"//[^\n]*", "", path.read_text())
        typedefs = {m.group(2): (m.group(1), m.group(3)) for m in re.finditer(r"typedef\s+(\w+)\s+(\w+)\[(\d+)\];", text)}
        package = re.match(r"\s*(?:#include[^\n]*\n\s*)*module\s+(\w+)", text).group(1)
        for m in re.finditer(r"(@final\s+)?struct\s+(\w+)\s*\{(.*?)\};", text, re.S):
            final, name, body = m.group(1), m.group(2), m.group(3)
            if not final:
                sys.exit(f"{path}: struct {name} is not @final")
            if not name.endswith("_"):
                sys.exit(f"{path}: struct {name} does not follow ROS 2 DDS naming (Type_)")
            fields = []
            for decl in [d.strip() for d in body.split(";") if d.strip()]:
                seq = re.match(r"sequence<\s*([\w:]+)\s*>\s+(\w+)$", decl)
                if seq:
                    fields.append((ros_type(seq.group(1), package) + "[]", seq.group(2)))
                    continue
                kind, field = decl.split()
                array = re.match(r"(\w+)\[(\d+)\]$", field)  # uint8 data[16]
                bounded = re.match(r"string<(\d+)>$", kind)  # string<256>
                if array:
                    fields.append((ros_type(kind, package) + f"[{array.group(2)}]", array.group(1)))
                elif bounded:
                    fields.append((f"string<={bounded.group(1)}", field))
                elif kind in typedefs:
                    base, size = typedefs[kind]
                    fields.append((ros_type(base, package) + f"[{size}]", field))
                else:
                    fields.append((ros_type(kind, package), field))
            structs[f"{package}/{name[:-1]}"] = (path, fields)
    return structs


def ros_type(idl_type, package):
    if idl_type in PRIMITIVES:
        return PRIMITIVES[idl_type]
    m = re.match(r"(\w+)::msg::dds_::(\w+)_$", idl_type)
    if not m:
        sys.exit(f"type {idl_type} is not in ROS 2 DDS naming")
    return f"{m.group(1)}/{m.group(2)}"


def msg_fields(path, package):
    fields = []
    for line in path.read_text().splitlines():
        line = line.split("#")[0].strip()
        if not line or re.match(r"\S+\s+\w+\s*=", line):  # blank, comment or a constant
            continue
        kind, name = line.split()[:2]
        array = ""
        m = re.match(r"([\w/]+)(\[\d*\])?$", kind)
        if not m:
            m = re.match(r"(string<=\d+)()$", kind)  # a bounded string
        kind, array = m.group(1), m.group(2) or ""
        # ROS 2's char is uint8 and its byte an IDL octet (rosidl), both one unsigned byte.
        kind = "uint8" if kind in ("char", "byte") else kind
        if kind not in PRIMITIVES.values() and "/" not in kind and not kind.startswith("string<="):
            kind = f"{package}/{kind}"
        fields.append((kind + array, name))
    return fields


def main():
    idl_dir, reference_dir = map(pathlib.Path, sys.argv[1:3])
    structs = idl_structs(idl_dir)
    definitions = {}
    for path in reference_dir.rglob("*.msg"):
        definitions[f"{path.parent.parent.name}/{path.stem}"] = path  # <package>/msg/<Type>.msg
    for path in (idl_dir / "zenith_msgs" / "ros2" / "msg").glob("*.msg"):
        definitions[f"zenith_msgs/{path.stem}"] = path
    failures = 0
    for name, (idl_path, fields) in sorted(structs.items()):
        if name not in definitions:
            print(f"FAIL: {name} ({idl_path}) has no ROS 2 message definition")
            failures += 1
            continue
        keywords = [f for _, f in fields if f.lower() in IDL_KEYWORDS]
        if keywords:
            print(f"FAIL: {name}: field names {keywords} are IDL keywords")
            failures += 1
            continue
        expected = msg_fields(definitions[name], name.split("/")[0])
        if fields != expected:
            print(f"FAIL: {name}: IDL {fields}\n      msg {expected}")
            failures += 1
        else:
            print(f"ok: {name} ({len(fields)} fields)")
    for name in sorted(set(definitions) - set(structs)):
        print(f"FAIL: {name} is defined for ROS 2 but has no IDL struct")
        failures += 1
    print(f"{len(structs) - failures} passed, {failures} failed")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
