#!/usr/bin/env python3
"""The crate's public items, one per line (`kind path`), read from rustdoc's own index
(`target/doc/smoothpath/all.html`, written by `cargo doc --no-deps`): every struct, enum,
trait, function, type alias, constant and macro a user of the default features can name.

    python3 scripts/public_items.py            # print the list
    python3 scripts/public_items.py --write    # refresh src/public-items.txt
    python3 scripts/public_items.py --check    # CI: fail if the list is stale

The committed list makes an API change show in review: a new, renamed or dropped public
item changes this file. (Methods and fields are not in rustdoc's index; they are
reviewed in the code.)
"""

import html
import pathlib
import re
import sys

ROOT = pathlib.Path(__file__).resolve().parent.parent
INDEX = ROOT / "target" / "doc" / "smoothpath" / "all.html"
LIST = ROOT / "src" / "public-items.txt"
# rustdoc's section ids and the kind word written for each.
KINDS = {
    "structs": "struct",
    "enums": "enum",
    "traits": "trait",
    "functions": "fn",
    "types": "type",
    "constants": "const",
    "statics": "static",
    "macros": "macro",
    "unions": "union",
}


def items(text: str) -> list[str]:
    """`kind path` for every item of rustdoc's all-items page, sorted."""
    out = []
    sections = re.split(r'<h3 id="([a-z-]+)">', text)
    # re.split with a group: [before, id1, body1, id2, body2, ...]
    for sid, body in zip(sections[1::2], sections[2::2]):
        kind = KINDS.get(sid)
        if kind is None:
            raise SystemExit(f"{INDEX}: unknown section `{sid}` (rustdoc changed its page?)")
        for name in re.findall(r'<li><a href="[^"]+">([^<]+)</a></li>', body):
            out.append(f"{kind} smoothpath::{html.unescape(name)}")
    if not out:
        raise SystemExit(f"{INDEX}: no items found (rustdoc changed its page?)")
    return sorted(out)


def main() -> int:
    if not INDEX.is_file():
        print(f"{INDEX} is missing: run `cargo doc --no-deps` first", file=sys.stderr)
        return 1
    text = "\n".join(items(INDEX.read_text(encoding="utf-8"))) + "\n"
    mode = sys.argv[1] if len(sys.argv) > 1 else ""
    if mode == "--write":
        LIST.write_text(text, encoding="utf-8")
        print(f"wrote {LIST.relative_to(ROOT)} ({text.count(chr(10))} items)")
    elif mode == "--check":
        old = LIST.read_text(encoding="utf-8") if LIST.is_file() else ""
        if old != text:
            was, now = set(old.splitlines()), set(text.splitlines())
            for line in sorted(now - was):
                print(f"+ {line}", file=sys.stderr)
            for line in sorted(was - now):
                print(f"- {line}", file=sys.stderr)
            print(
                f"{LIST.relative_to(ROOT)} is stale: the public API changed; review the lines "
                "above and run `python3 scripts/public_items.py --write`",
                file=sys.stderr,
            )
            return 1
        print(f"public API: {text.count(chr(10))} items, as listed in {LIST.relative_to(ROOT)}")
    elif mode == "":
        sys.stdout.write(text)
    else:
        print(f"usage: {sys.argv[0]} [--write|--check]", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
