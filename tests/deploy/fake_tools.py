#!/usr/bin/python3
# Stand-ins for the Netronome and BMv2 tools, used by the deploy tests (tests/deploy/deploy_fakes.h
# installs one small shell wrapper per tool name that runs this file). Each invocation is
# appended to $FAKE_LOG as one JSON line; switch state lives in $FAKE_STATE so a later
# read-back sees what an earlier load wrote, the way a real RTE or simple_switch would.
#
# Failure injection: $FAKE_FAIL is a comma-separated list of TOOL[:WORD][#N] — fail the
# N-th (default: every) invocation of TOOL whose arguments contain WORD.
# $FAKE_CORRUPT=1 makes read-backs report one value off by one (a verify mismatch);
# $FAKE_CORRUPT=once does so for the first read-back only.
# $FAKE_TRAFFIC=1 makes rtecli register reads return values the data plane wrote since the load.
# $FAKE_CLI_DIE=CMD makes a simple_switch_CLI session that contains CMD exit 1 untouched.
# $FAKE_NFP_META picks how the fake nfp4build spells a user-metadata key meta.f in
# pif_design.json: unset "scalars.metadata@f" (the SDK reference; smartNIC-upf's build has
# "scalars.metadata_t@f" for its struct metadata_t), "ingress" "ingress::scalars.metadata@f"
# (COMSYS fillTrigTables.py), "metadata_t" "scalars.metadata_t@f" (smartNIC-upf's build),
# "nomatch" a spelling no key maps to.
# $FAKE_NFP_CLONE_SPEC=metadata makes the fake nfp4build's pif_actions.c take every clone's
# spec from a bare name, as SDK 6.0.1's generator writes one from a metadata field.
# $FAKE_CLONES=REQUESTED:SEEN:TYPE is pose traffic since the load: the clone diagnostics
# (clone_requested[0], clone_seen[0] and clone_seen[1] = 0x100 | TYPE) read so.
#
# Output shapes follow the real tools: rtecli -j prints the RTE Thrift structures as JSON
# (match/actions as JSON text); simple_switch_CLI prints "RuntimeCmd: " prompts, table_dump
# blocks ("Dumping entry 0x0" / "Match key:" / "* f : EXACT 0001" / "Action entry: a - 01"),
# and error lines such as "Invalid table operation (DUPLICATE_ENTRY)".
import json
import os
import re
import socket
import sys
import time

TOOL = sys.argv[1]
ARGS = sys.argv[2:]
STATE = os.environ.get("FAKE_STATE", "/tmp")


def log(stdin_text=None):
    entry = {"tool": TOOL, "argv": ARGS}
    if stdin_text is not None:
        entry["stdin"] = stdin_text
    with open(os.environ["FAKE_LOG"], "a") as f:
        f.write(json.dumps(entry) + "\n")


def load(name, default):
    path = os.path.join(STATE, name)
    if os.path.exists(path):
        with open(path) as f:
            return json.load(f)
    return default


def save(name, value):
    path = os.path.join(STATE, name)
    with open(path + ".tmp", "w") as f:
        json.dump(value, f, indent=1, sort_keys=True)
    os.replace(path + ".tmp", path)


def should_fail(words):
    spec = os.environ.get("FAKE_FAIL", "")
    counts = load("fail-counts.json", {})
    hit = False
    for item in filter(None, spec.split(",")):
        nth = None
        if "#" in item:
            item, n = item.split("#")
            nth = int(n)
        tool, _, word = item.partition(":")
        if tool != TOOL or (word and word not in words):
            continue
        counts[item] = counts.get(item, 0) + 1
        if nth is None or counts[item] == nth:
            hit = True
    save("fail-counts.json", counts)
    return hit


def corrupt():
    mode = os.environ.get("FAKE_CORRUPT", "")
    if mode == "1":
        return True
    if mode == "once":  # only the first read-back lies: a rollback's verify then passes
        counts = load("fail-counts.json", {})
        if counts.get("corrupted"):
            return False
        counts["corrupted"] = 1
        save("fail-counts.json", counts)
        return True
    return False


def reachable(host, port):
    try:
        with socket.create_connection((host, int(port)), timeout=2):
            return True
    except OSError:
        return False


def option(args, name):
    for i, a in enumerate(args):
        if a == name and i + 1 < len(args):
            return args[i + 1]
    return None


# ---------------------------------------------------------------- Netronome

def nfp4build():
    log()
    if should_fail(ARGS):
        sys.stderr.write("nfp4c: main.p4(12): error: syntax error, unexpected IDENTIFIER\n"
                         "ERROR: nfp4c failed, exiting\n")
        sys.exit(1)
    nffw, pif, p4 = option(ARGS, "-o"), option(ARGS, "-p"), option(ARGS, "-4")
    for src in [p4, option(ARGS, "-c")]:
        if src and not os.path.exists(src):
            sys.stderr.write("ERROR: cannot open %s\n" % src)
            sys.exit(1)
    os.makedirs(os.path.join(pif, "callbackapi"), exist_ok=True)
    with open(p4) as f:
        design = p4_design(f.read())
    design["vendor"]["frontend_source_info"] = {"source_files": [p4]}
    design["platform"] = option(ARGS, "-l")
    with open(os.path.join(pif, "pif_design.json"), "w") as f:
        json.dump(design, f, indent=4)
    with open(os.path.join(pif, "pif_actions.c"), "w") as f:
        f.write(pif_actions(open(p4).read()))
    with open(nffw, "w") as f:
        f.write("fake nffw built from %s\n" % p4)
    print("nfp4c -o %s/pif_design.json %s" % (pif, p4))
    print("nfirc ... OK")
    print("Linking %s" % nffw)
    print("Done")


def pif_actions(text):
    """The clone primitives of pif_actions.c as SDK 6.0.1's generator writes them
    (nfp_pif_gen/action_implementations/cloning): the spec from an action parameter as
    _pif_act_data->NAME, a constant as itself, anything else as a bare layout name (which
    is no destination). $FAKE_NFP_CLONE_SPEC=metadata writes every spec the last way."""
    text = re.sub(r"//[^\n]*", "", text)
    out = ["/* Copyright (C) 2015-2016,  Netronome Systems, Inc.  All rights reserved. */", ""]
    for m in re.finditer(r"action\s+(\w+)\s*\(([^)]*)\)\s*\{", text):
        depth, i = 1, m.end()
        while depth and i < len(text):
            depth += {"{": 1, "}": -1}.get(text[i], 0)
            i += 1
        body = text[m.end():i]
        params = [p.split()[-1] for p in m.group(2).split(",") if p.strip()]
        for arg in re.findall(r"clone\s*\(\s*CloneType\.I2E\s*,\s*([^),]+)\)", body):
            arg = arg.strip()
            if os.environ.get("FAKE_NFP_CLONE_SPEC") == "metadata" or not (arg in params or re.match(r"^(0x[0-9a-fA-F]+|\d+)$", arg)):
                spec = arg.replace("meta.", "scalars.").replace(".", "_")
            elif arg in params:
                spec = "_pif_act_data->" + arg
            else:
                spec = "0x%x" % int(arg, 0)
            out += ["static int pif_action_exec_ingress__%s(__lmem uint32_t *_pif_parrep, __xread uint32_t *_pif_actdatabuf)" % m.group(1),
                    "{",
                    "        /* clone_ingress_pkt_to_egress(%s) */" % arg,
                    "            if (stdmd->egress_instance < PIF_MAX_NUM_CLONES) {",
                    "                unsigned int _pif_clone_spec;",
                    "                _pif_clone_spec = %s;" % spec,
                    "                PIF_HEADER_SET_standard_metadata___clone_spec(stdmd, _pif_clone_spec);",
                    "            }",
                    "}", ""]
    return "\n".join(out) + "\n"


def design_field(expr):
    """A P4 key expression as nfp4c spells it in pif_design.json's matches[].field."""
    parts = expr.split(".")
    if parts[0] == "meta" and len(parts) == 2:
        mode = os.environ.get("FAKE_NFP_META", "")
        if mode == "ingress":
            return "ingress::scalars.metadata@" + parts[1]
        if mode == "metadata_t":
            return "scalars.metadata_t@" + parts[1]
        if mode == "nomatch":
            return "scalars.metadata@" + parts[1] + "_0"
        return "scalars.metadata@" + parts[1]
    if parts[0] == "hdr":
        return ".".join(parts[1:])
    return expr


def p4_design(text):
    """The parts of pif_design.json deploy reads, derived from the program: vendor.tables_info
    (name "control::table", matches[].field) and vendor.register_info (bare register names),
    shaped as jniyfish/smartNIC-upf output/pif_design.json."""
    text = re.sub(r"//[^\n]*", "", text)
    consts = {}
    for n, v in re.findall(r"const\s+bit<\d+>\s+(\w+)\s*=\s*(\w+)\s*;", text):
        try:
            consts[n] = int(v, 0)
        except ValueError:
            pass
    tables, registers = {}, {}
    controls = [(m.start(), m.group(1)) for m in re.finditer(r"control\s+(\w+)\s*\(", text)]
    for m in re.finditer(r"table\s+(\w+)\s*\{", text):
        control = [c for at, c in controls if at < m.start()][-1]
        body = text[m.end():text.find("actions", m.end())]
        key = re.search(r"key\s*=\s*\{([^}]*)\}", body)
        matches = []
        for expr, kind in re.findall(r"([\w.]+)\s*:\s*(\w+)\s*;", key.group(1) if key else ""):
            matches.append({"field": design_field(expr), "type": kind, "class": "field"})
        name = "%s::%s" % (control, m.group(1))
        tables[name] = {"name": name, "constant_default": False, "matches": matches, "id": len(tables)}
    for width, size, name in re.findall(r"register<bit<(\d+)>>\((\w+)\)\s+(\w+)\s*;", text):
        count = int(size) if size.isdigit() else consts.get(size, 64)
        registers[name] = {"name": name, "width": int(width), "size": count}
    return {"generic": {"tables_info": {n: {"name": n} for n in tables}},
            "vendor": {"tables_info": tables, "register_info": registers}}


def rte_state(port):
    return load("rte-%s.json" % port, {"loaded": False, "tables": {}, "registers": {}, "design": None})


def check_match_fields(table, match, design_tables):
    """As a card: a rule's match fields must be the design's (matches[].field)."""
    if design_tables is None:
        return
    fields = [m["field"] for m in design_tables.get(table, {}).get("matches", [])]
    for k in match:
        if k not in fields:
            sys.stderr.write("Error: table '%s' has no match field '%s' (fields: %s)\n" % (table, k, ", ".join(fields)))
            sys.exit(1)


def config_tables(cfg, design=None):
    design_tables = design["vendor"]["tables_info"] if design else None
    tables = {}
    for name, t in cfg.get("tables", {}).items():
        if design_tables is not None and name not in design_tables:
            sys.stderr.write("Error: table '%s' not in the design\n" % name)
            sys.exit(1)
        for r in t.get("rules", []):
            check_match_fields(name, r.get("match", {}), design_tables)
        tables[name] = {"rules": t.get("rules", []), "default_rule": t.get("default_rule")}
    regs = {}
    # The design's registers exist from the load, zeroed, whether or not the config sets them.
    for name, info in (design["vendor"].get("register_info", {}) if design else {}).items():
        regs[name] = [0] * max(info.get("size", 64), 2)
    clones = os.environ.get("FAKE_CLONES")
    if clones and "clone_seen" in regs and "clone_requested" in regs:
        requested, seen, kind = (int(v) for v in clones.split(":"))
        regs["clone_requested"][0] = requested
        regs["clone_seen"][0], regs["clone_seen"][1] = seen, (0x100 | kind) if seen or kind else 0
    for c in cfg.get("registers", {}).get("configs", []):
        name = c.get("register", c.get("name"))
        if "::" in name or (design and name not in regs):
            # The RTE knows registers by their bare P4 name only (RTEInterface GetRegisterByName).
            sys.stderr.write("error: Register '%s' not found\n" % name)
            sys.exit(1)
        size = max(c.get("index", 0) + c.get("count", 1), 64)
        values = regs.setdefault(name, [0] * size)
        for i in range(c.get("index", 0), c.get("index", 0) + c.get("count", 1)):
            values[i] = int(str(c["value"]), 0)
    return tables, regs


def rtecli():
    args = list(ARGS)
    host, port, as_json = "localhost", "20206", False
    while args and args[0] in ("-r", "-p", "-j"):
        flag = args.pop(0)
        if flag == "-j":
            as_json = True
        elif flag == "-r":
            host = args.pop(0)
        else:
            port = args.pop(0)
    log()
    if not reachable(host, port):
        sys.stderr.write("Error: could not connect to RTE at %s:%s: [Errno 111] Connection refused\n" % (host, port))
        sys.exit(1)
    if should_fail(args):
        sys.stderr.write("Error: RTE call failed: %s returned error (code -1)\n" % " ".join(args[:2]))
        sys.exit(1)
    st = rte_state(port)
    sub = args[0] if args else ""
    if sub == "status":
        out = {"is_loaded": st["loaded"], "uuid": "fake", "frontend_source": st["design"] or "",
               "frontend_build_date": "", "load_time": 0, "uptime": 1}
        print(json.dumps(out) if as_json else repr(out))
    elif sub == "design-load":
        nffw, design, cfg = option(args, "-f"), option(args, "-p"), option(args, "-c")
        for f in [nffw, design, cfg]:
            if f and not os.path.exists(f):
                sys.stderr.write("Error: file not found: %s\n" % f)
                sys.exit(1)
        st["loaded"], st["design"] = True, nffw
        design = json.load(open(design)) if design else {}
        st["design_json"] = design if "vendor" in design else None
        st["tables"], st["registers"] = config_tables(json.load(open(cfg)) if cfg else {}, st["design_json"])
        save("rte-%s.json" % port, st)
    elif sub == "design-unload":
        st["loaded"], st["design"], st["tables"], st["registers"] = False, None, {}, {}
        st["design_json"] = None
        save("rte-%s.json" % port, st)
    elif sub == "config-reload":
        st["tables"], st["registers"] = config_tables(json.load(open(option(args, "-c"))), st.get("design_json"))
        save("rte-%s.json" % port, st)
    elif sub == "tables":
        rest = args[1:]
        table = option(rest, "-t")
        verb = rest[-1] if rest and rest[-1] in ("list", "list-rules") else (rest[2] if len(rest) > 2 else "")
        if rest == ["list"]:
            out = [{"tbl_name": n, "tbl_id": i + 1, "tbl_entries_max": 4096}
                   for i, n in enumerate(sorted(st["tables"]))]
            print(json.dumps(out))
            return
        if table not in st["tables"]:
            sys.stderr.write("Error: table '%s' not found\n" % table)
            sys.exit(1)
        t = st["tables"][table]
        if verb == "list-rules":
            lie = corrupt()
            out = []
            for i, r in enumerate(t["rules"]):
                data = json.loads(json.dumps(r.get("action", {})))
                numeric = [k for k in sorted(data.get("data", {})) if str(data["data"][k]["value"]).lstrip("-").isdigit()]
                if lie and numeric:
                    lie = False
                    data["data"][numeric[0]]["value"] = str(int(str(data["data"][numeric[0]]["value"]), 0) + 1)
                # A card reads exact keys back with "mask": "" and priority 0 when none was set
                # (smartnic-tutorials list-rules transcript; sdk6_rte.thrift TableEntry).
                match = {k: dict(v, mask="") if isinstance(v, dict) and "mask" not in v else v
                         for k, v in r.get("match", {}).items()}
                e = {"rule_name": r["name"], "default_rule": False, "match": json.dumps(match),
                     "actions": json.dumps(data), "priority": r.get("priority", 0), "timeout_seconds": 0}
                out.append(e)
            if t.get("default_rule"):
                d = t["default_rule"]
                out.append({"rule_name": "application_default", "default_rule": True, "match": "{ }",
                            "actions": json.dumps(d.get("action", {})), "priority": 0, "timeout_seconds": 0})
            print(json.dumps(out))
            return
        # tables -t T add|edit|delete -r RULE [-m MATCH] [-a ACTION] [-p PRIO]
        op = [a for a in rest if a in ("add", "edit", "delete")]
        name = option(rest, "-r")
        # sdk6_rte_cli.py checks these before it branches on the verb, delete included.
        for flag, what in (("-r", "rule name"), ("-m", "match"), ("-a", "action")):
            if op and option(rest, flag) is None:
                sys.stderr.write("error: %s is required\n" % what)
                sys.exit(1)
        rules = t["rules"]
        existing = [r for r in rules if r["name"] == name]
        if op == ["add"]:
            if existing:
                sys.stderr.write("Error: rule '%s' already exists\n" % name)
                sys.exit(1)
            r = {"name": name, "match": json.loads(option(rest, "-m")), "action": json.loads(option(rest, "-a"))}
            check_match_fields(table, r["match"], (st.get("design_json") or {}).get("vendor", {}).get("tables_info"))
            if option(rest, "-p") is not None:
                r["priority"] = int(option(rest, "-p"))
            rules.append(r)
        elif op == ["edit"]:
            if not existing:
                sys.stderr.write("Error: rule '%s' not found\n" % name)
                sys.exit(1)
            if option(rest, "-m") is not None:
                existing[0]["match"] = json.loads(option(rest, "-m"))
                check_match_fields(table, existing[0]["match"],
                                   (st.get("design_json") or {}).get("vendor", {}).get("tables_info"))
            existing[0]["action"] = json.loads(option(rest, "-a"))
        elif op == ["delete"]:
            if not existing:
                sys.stderr.write("Error: rule '%s' not found\n" % name)
                sys.exit(1)
            rules.remove(existing[0])
        else:
            sys.stderr.write("Error: unknown tables command %s\n" % rest)
            sys.exit(2)
        save("rte-%s.json" % port, st)
    elif sub == "registers":
        rest = args[1:]
        name = option(rest, "-r")
        if name not in st["registers"]:
            sys.stderr.write("Error: register '%s' not found\n" % name)
            sys.exit(1)
        values = st["registers"][name]
        if rest and rest[0] == "get":
            # As the real one: -c defaults to -1, the register's whole size (RTEInterface.py
            # ResolveToRegisterArrayArg: count = reg.count), counted from -i.
            i, n = int(option(rest, "-i") or 0), int(option(rest, "-c") or -1)
            n = len(values) if n < 0 else n
            if i + n > len(values):
                sys.stderr.write("error: ARGINVALID: Error in register_retrieve\n")
                sys.exit(1)
            # $FAKE_TRAFFIC: packets flowed since the load and the data plane wrote the register.
            bump = (1 if corrupt() else 0) + (5 if os.environ.get("FAKE_TRAFFIC") else 0)
            print(json.dumps(["0x%08x" % (values[k] + bump) for k in range(i, min(i + n, len(values)))]))
        elif rest and rest[-1] == "set":
            i, n = int(option(rest, "-i") or 0), int(option(rest, "-c") or 1)
            for k in range(i, i + n):
                values[k] = int(option(rest, "-s"), 0)
            save("rte-%s.json" % port, st)
        else:
            sys.stderr.write("Error: unknown registers command %s\n" % rest)
            sys.exit(2)
    else:
        sys.stderr.write("usage: rtecli [-r HOST] [-p PORT] [-j] {status,design-load,...}\n")
        sys.exit(2)


# ---------------------------------------------------------------- BMv2

def p4c_bm2_ss():
    log()
    if should_fail(ARGS):
        sys.stderr.write("main.p4(7): [--Werror=not-found] error: Header_t: declaration not found\n")
        sys.exit(1)
    out, p4info = option(ARGS, "-o"), option(ARGS, "--p4runtime-files")
    src = ARGS[-1]
    if not os.path.exists(src):
        sys.stderr.write("error: %s: No such file or directory\n" % src)
        sys.exit(1)
    with open(out, "w") as f:
        json.dump({"program": src, "__meta__": {"version": [2, 23], "compiler": "fake p4c-bm2-ss"}}, f)
    if p4info:
        with open(p4info, "w") as f:
            f.write("pkg_info { arch: \"v1model\" }\n")


def bmv2_state(port):
    return load("bmv2-%s.json" % port, {"config": None, "tables": {}, "defaults": {}, "mirrors": {}, "next": {}})


def simple_switch():
    log()
    port = int(option(ARGS, "--thrift-port") or 9090)
    if should_fail(ARGS):
        sys.stderr.write("Error: could not open interface\n")
        sys.exit(1)
    st = bmv2_state(port)
    general, target = (ARGS[:ARGS.index("--")], ARGS[ARGS.index("--") + 1:]) if "--" in ARGS else (ARGS, [])
    st.update({"config": general[-1], "tables": {}, "defaults": {}, "mirrors": {}, "next": {},
               "swap": "--enable-swap" in target})
    save("bmv2-%s.json" % port, st)
    delay = float(os.environ.get("FAKE_SS_DELAY", "0"))
    time.sleep(delay)  # a real switch takes a moment before its Thrift server listens
    srv = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
    srv.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
    srv.bind(("127.0.0.1", port))
    srv.listen(64)
    print("Thrift server was started", flush=True)
    srv.settimeout(0.5)
    end = time.time() + float(os.environ.get("FAKE_SS_LIFETIME", "60"))
    while time.time() < end:
        try:
            conn, _ = srv.accept()
            conn.close()
        except socket.timeout:
            pass


def cli_value(text):
    return int(text, 0)


def hexed(value, width=4):
    return "%0*x" % (width, value % (1 << (4 * width)))


def simple_switch_CLI():
    port = int(option(ARGS, "--thrift-port") or 9090)
    text = sys.stdin.read()
    log(text)
    if not reachable("127.0.0.1", port):
        print("Could not connect to thrift client on port %d" % port)
        print("Make sure the switch is running and that you have the right port")
        sys.exit(1)
    die = os.environ.get("FAKE_CLI_DIE")  # a session with this command dies before it runs anything
    if die and any(l.split()[:1] == [die] for l in text.splitlines()):
        sys.stderr.write("TTransportException: Could not connect to 127.0.0.1:%d\n" % port)
        sys.exit(1)
    st = bmv2_state(port)
    out = ["Obtaining JSON from switch...", "Done", "Control utility for runtime P4 table manipulation"]
    failing = should_fail([l.split()[0] for l in text.splitlines() if l.strip()])
    for line in text.splitlines():
        words = line.split()
        if not words:
            continue
        cmd, rest = words[0], words[1:]
        prompt = "RuntimeCmd: "
        if failing and cmd in ("table_add", "table_modify", "mirroring_add"):
            out.append(prompt + "Invalid table operation (DUPLICATE_ENTRY)")
            failing = False
            continue
        if cmd == "table_add":
            table, action = rest[0], rest[1]
            arrow = rest.index("=>")
            entry = {"action": action, "match": rest[2:arrow], "params": rest[arrow + 1:]}
            handle = st["next"].get(table, 0)
            st["next"][table] = handle + 1
            st["tables"].setdefault(table, {})[str(handle)] = entry
            out.append(prompt + "Adding entry to exact match table %s" % table)
            out.append("Entry has been added with handle %d" % handle)
        elif cmd == "table_modify":
            table, action, handle = rest[0], rest[1], rest[2]
            if handle not in st["tables"].get(table, {}):
                out.append(prompt + "Invalid table operation (INVALID_HANDLE)")
                continue
            st["tables"][table][handle].update({"action": action, "params": rest[4:] if rest[3:4] == ["=>"] else rest[3:]})
            out.append(prompt + "Modifying entry %s for direct table %s" % (handle, table))
        elif cmd == "table_delete":
            table, handle = rest[0], rest[1]
            if handle not in st["tables"].get(table, {}):
                out.append(prompt + "Invalid table operation (INVALID_HANDLE)")
                continue
            del st["tables"][table][handle]
            out.append(prompt + "Deleting entry %s from %s" % (handle, table))
        elif cmd == "table_set_default":
            st["defaults"][rest[0]] = {"action": rest[1], "params": rest[2:]}
            out.append(prompt + "Setting default action of %s" % rest[0])
        elif cmd == "mirroring_add":
            st["mirrors"][rest[0]] = int(rest[1])
            out.append(prompt)
        elif cmd == "load_new_config_file":
            if st.get("swap") is False:  # started without --enable-swap, as the real one refuses
                out.append(prompt + "Invalid swap operation (CONFIG_SWAP_DISABLED)")
                continue
            st["pending_config"] = rest[0]
            out.append(prompt)
        elif cmd == "swap_configs":
            st.update({"config": st.pop("pending_config", st["config"]), "tables": {}, "defaults": {}, "next": {}})
            out.append(prompt)
        elif cmd == "register_write":
            st.setdefault("registers", {}).setdefault(rest[0], {})[rest[1]] = cli_value(rest[2])
            out.append(prompt)
        elif cmd == "register_reset":
            st.setdefault("registers", {})[rest[0]] = {}
            out.append(prompt)
        elif cmd == "register_read":
            value = st.get("registers", {}).get(rest[0], {}).get(rest[1], 0)
            out.append(prompt + "%s[%s]= %d" % (rest[0], rest[1], value))
        elif cmd == "table_num_entries":
            out.append(prompt + str(len(st["tables"].get(rest[0], {}))))
        elif cmd == "mirroring_get":
            if rest[0] in st["mirrors"]:
                out.append(prompt + "MirroringSessionConfig(port=%d, mgid=None)" % st["mirrors"][rest[0]])
            else:
                out.append(prompt + "Invalid mirroring operation (SESSION_NOT_FOUND)")
        elif cmd == "table_dump":
            table = rest[0]
            out.append(prompt + "==========")
            out.append("TABLE ENTRIES")
            for i, (handle, e) in enumerate(sorted(st["tables"].get(table, {}).items(), key=lambda kv: int(kv[0]))):
                out.append("**********")
                out.append("Dumping entry 0x%x" % int(handle))
                out.append("Match key:")
                for k, m in enumerate(e["match"]):
                    out.append("* key_%d               : EXACT     %s" % (k, hexed(cli_value(m))))
                params = [cli_value(p) for p in e["params"]]
                if corrupt() and i == 0 and params:
                    params[0] += 1
                out.append("Action entry: %s - %s" % (e["action"], ", ".join(hexed(p) for p in params)))
            out.append("==========")
            out.append("Dumping default entry")
            d = st["defaults"].get(table)
            if d:
                out.append("Action entry: %s - %s" % (d["action"], ", ".join(hexed(cli_value(p)) for p in d["params"])))
            else:
                out.append("EMPTY")
            out.append("==========")
        else:
            out.append(prompt + "*** Unknown syntax: %s" % line)
    out.append("RuntimeCmd: ")
    save("bmv2-%s.json" % port, st)
    print("\n".join(out))


{"nfp4build": nfp4build, "rtecli": rtecli, "p4c-bm2-ss": p4c_bm2_ss, "simple_switch": simple_switch,
 "simple_switch_CLI": simple_switch_CLI}[TOOL]()
