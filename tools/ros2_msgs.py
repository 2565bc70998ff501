#!/usr/bin/python3
"""The ROS 2 message package ros2/coplan_msgs from idl/coplan.idl, the one source of the wire types.
  tools/ros2_msgs.py            (re)write ros2/coplan_msgs/msg/*.msg
  tools/ros2_msgs.py --check    exit 1 naming each file that is missing, stale or not made from the IDL
  tools/ros2_msgs.py --dds-idl OUT   write the DDS IDL that ROS 2 makes of the package's .msg files
  tools/ros2_msgs.py --type-hashes OUT   write each message's ROS 2 type hash (RIHS01) as a C++ table
  tools/ros2_msgs.py --type-hash TYPE    print one message's type hash

Each @final struct of module coplan::msg becomes msg/<Type>.msg: its fields in the IDL's order with
the ROS 2 types of the same wire layout (int32 -> int32, double -> float64, boolean -> bool,
sequence<T> -> T[], T name[N] -> T[N]); the IDL's comments come along as '#' comments. A key
(@key) has no ROS 2 equivalent and is dropped (ROS 2 topics are keyless); the field stays."""
import argparse, hashlib, json, os, re, sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
IDL = os.path.join(ROOT, "idl", "coplan.idl")
MSG_DIR = os.path.join(ROOT, "ros2", "coplan_msgs", "msg")
TYPES = {"int32": "int32", "int64": "int64", "uint8": "uint8", "uint32": "uint32", "uint64": "uint64",
         "double": "float64", "float": "float32", "boolean": "bool", "string": "string"}
FIELD = re.compile(r"^(?:@key\s+)?(sequence<(\w+)>|\w+)\s+(\w+)(?:\[(\d+)\])?;\s*(?://\s?(.*))?$")


class IdlError(Exception):
    pass


def ros_type(idl_type, elem, size, where):
    base = elem if elem else idl_type
    if base not in TYPES:
        raise IdlError(f"{where}: type '{base}' has no ROS 2 counterpart here (known: {', '.join(sorted(TYPES))})")
    return TYPES[base] + ("[]" if elem else f"[{size}]" if size else "")


def parse(text):
    """[(name, header comment lines, [(ros type, field, comment)])] in the IDL's order."""
    structs, comments, cur = [], [], None
    for n, raw in enumerate(text.splitlines(), 1):
        line = raw.strip()
        where = f"{IDL}:{n}"
        if cur is None:
            m = re.match(r"^struct (\w+) \{$", line)
            if m:
                cur = (m.group(1), comments, [])
                comments = []
            elif line.startswith("//"):
                comments.append(line[2:].strip())
            elif line != "@final":
                comments = []
            continue
        if line == "};":
            structs.append(cur)
            cur = None
        elif line.startswith("//"):
            cur[2].append((None, None, line[2:].strip()))  # a comment line inside the struct
        elif line:
            m = FIELD.match(line)
            if not m:
                raise IdlError(f"{where}: not a field this script reads: {line!r}")
            cur[2].append((ros_type(m.group(1), m.group(2), m.group(4), where), m.group(3), m.group(5) or ""))
    if cur is not None:
        raise IdlError(f"{IDL}: struct {cur[0]} is not closed")
    if not structs:
        raise IdlError(f"{IDL}: no struct found")
    return structs


def render(name, header, fields):
    out = [f"# coplan {name}: made by tools/ros2_msgs.py from idl/coplan.idl (do not edit; run the script)."]
    out += [f"# {c}".rstrip() for c in header]
    for t, field, comment in fields:
        if t is None:
            out.append(f"# {comment}".rstrip())
        else:
            out.append(f"{t} {field}" + (f"  # {comment}" if comment else ""))
    return "\n".join(out) + "\n"


# ROS 2's primitive types -> the DDS IDL types rosidl_generator_dds_idl gives them.
DDS_TYPES = {"int32": "long", "int64": "long long", "uint8": "octet", "uint32": "unsigned long",
             "uint64": "unsigned long long", "float64": "double", "float32": "float", "bool": "boolean",
             "string": "string"}
MSG_FIELD = re.compile(r"^(\w+)(\[(\d*)\])? (\w+)(?:\s+#.*)?$")


def dds_struct(name, text, where):
    """struct <name>_ of one .msg's text, as rosidl_generator_dds_idl writes it."""
    out = ["    @final", f"    struct {name}_ {{"]
    for n, raw in enumerate(text.splitlines(), 1):
        line = raw.strip()
        if not line or line.startswith("#"):
            continue
        m = MSG_FIELD.match(line)
        if not m or m.group(1) not in DDS_TYPES:
            raise IdlError(f"{where}:{n}: not a field of a known ROS 2 primitive type: {line!r}")
        t, array, size, field = DDS_TYPES[m.group(1)], m.group(2), m.group(3), m.group(4)
        if array and not size:
            out.append(f"      sequence<{t}> {field};")
        else:
            out.append(f"      {t} {field}" + (f"[{size}]" if array else "") + ";")
    return out + ["    };"]


# ROS 2's field type ids (type_description_interfaces/msg/FieldType.msg); an array adds 48, an
# unbounded sequence 144.
FIELD_TYPE_IDS = {"uint8": 3, "int32": 6, "uint32": 7, "int64": 8, "uint64": 9, "float32": 10, "float64": 11,
                  "bool": 15, "string": 17}
ARRAY_OFFSET, SEQUENCE_OFFSET = 48, 144


def type_hash(name, text, where, package="coplan_msgs"):
    """RIHS01_<hex> of <package>/msg/<name>, from its .msg text (primitive fields only)."""
    fields = []
    for n, raw in enumerate(text.splitlines(), 1):
        line = raw.strip()
        if not line or line.startswith("#"):
            continue
        m = MSG_FIELD.match(line)
        if not m or m.group(1) not in FIELD_TYPE_IDS:
            raise IdlError(f"{where}:{n}: not a field of a known ROS 2 primitive type: {line!r}")
        array, size = m.group(2), m.group(3)
        tid = FIELD_TYPE_IDS[m.group(1)] + (0 if not array else ARRAY_OFFSET if size else SEQUENCE_OFFSET)
        fields.append({"name": m.group(4), "type": {"type_id": tid, "capacity": int(size) if size else 0,
                                                    "string_capacity": 0, "nested_type_name": ""}})
    desc = {"type_description": {"type_name": f"{package}/msg/{name}", "fields": fields},
            "referenced_type_descriptions": []}
    text = json.dumps(desc, ensure_ascii=True, allow_nan=False, indent=None, separators=(", ", ": "))
    return "RIHS01_" + hashlib.sha256(text.encode("utf-8")).hexdigest()


def msg_texts(msg_dir):
    """[(name, path, text)] of the .msg files, by name."""
    names = sorted(fn[:-4] for fn in os.listdir(msg_dir) if fn.endswith(".msg"))
    if not names:
        raise IdlError(f"{msg_dir}: no .msg file")
    out = []
    for name in names:
        path = os.path.join(msg_dir, name + ".msg")
        with open(path) as f:
            out.append((name, path, f.read()))
    return out


def type_hash_table(msg_dir):
    rows = [f'    {{"{name}", "{type_hash(name, text, path)}"}},' for name, path, text in msg_texts(msg_dir)]
    return "\n".join(["// Made by tools/ros2_msgs.py --type-hashes from ros2/coplan_msgs/msg/*.msg (do not edit): each",
                      "// message's ROS 2 type hash (RIHS01), {type, hash}, by type.", *rows]) + "\n"


def dds_idl(msg_dir):
    out = ["// Made by tools/ros2_msgs.py --dds-idl from ros2/coplan_msgs/msg/*.msg (do not edit): the DDS",
           "// types ROS 2 gives the package coplan_msgs (rosidl_generator_dds_idl's layout).",
           "module coplan_msgs {", "  module msg {", "  module dds_ {"]
    for name, path, text in msg_texts(msg_dir):
        out += dds_struct(name, text, path)
    return "\n".join(out + ["  };", "  };", "};"]) + "\n"


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--check", action="store_true", help="compare, write nothing")
    ap.add_argument("--dds-idl", metavar="OUT", help="write the DDS IDL of the package's .msg files to OUT")
    ap.add_argument("--type-hashes", metavar="OUT", help="write the messages' type hashes to OUT (C++ rows)")
    ap.add_argument("--type-hash", metavar="TYPE", help="print the type hash of message TYPE")
    ap.add_argument("--msg-dir", default=MSG_DIR, help="the .msg files (default: the package's)")
    a = ap.parse_args()
    try:
        if a.type_hash:
            path = os.path.join(a.msg_dir, a.type_hash + ".msg")
            with open(path) as f:
                print(type_hash(a.type_hash, f.read(), path))
            return
        for out, make in ((a.dds_idl, dds_idl), (a.type_hashes, type_hash_table)):
            if out:
                text = make(a.msg_dir)
                os.makedirs(os.path.dirname(os.path.abspath(out)), exist_ok=True)
                with open(out, "w") as f:
                    f.write(text)
        if a.dds_idl or a.type_hashes:
            return
    except (OSError, IdlError) as e:
        sys.exit(f"ros2_msgs: {e}")
    try:
        with open(IDL) as f:
            structs = parse(f.read())
    except (OSError, IdlError) as e:
        sys.exit(f"ros2_msgs: {e}")
    want = {f"{name}.msg": render(name, header, fields) for name, header, fields in structs}
    if a.check:
        bad = []
        have = set(os.listdir(MSG_DIR)) if os.path.isdir(MSG_DIR) else set()
        for fn, text in want.items():
            path = os.path.join(MSG_DIR, fn)
            if fn not in have:
                bad.append(f"{path}: missing")
            elif open(path).read() != text:
                bad.append(f"{path}: stale (not what idl/coplan.idl gives)")
        bad += [f"{os.path.join(MSG_DIR, fn)}: no struct of idl/coplan.idl makes it" for fn in sorted(have - set(want))]
        for b in bad:
            print(f"ros2_msgs: {b}; run tools/ros2_msgs.py", file=sys.stderr)
        sys.exit(1 if bad else 0)
    os.makedirs(MSG_DIR, exist_ok=True)
    for fn in sorted(os.listdir(MSG_DIR)):
        if fn.endswith(".msg") and fn not in want:
            os.remove(os.path.join(MSG_DIR, fn))
    for fn, text in want.items():
        with open(os.path.join(MSG_DIR, fn), "w") as f:
            f.write(text)
    print(f"ros2_msgs: wrote {len(want)} messages to {MSG_DIR}", file=sys.stderr)


if __name__ == "__main__":
    main()
