#!/usr/bin/env python3
"""The docs' key tables against the executables' declarations.

Each service page (docs/services/<page>.md) holds its executable's key table, as `<exe> --config-keys`
prints it from the declared parameters, between the two lines

    <!-- config-keys: phm-anomaly -->
    <!-- /config-keys -->

  config_keys.py BIN_DIR            check: exit 1 naming every page whose table differs (a ctest)
  config_keys.py BIN_DIR --update   rewrite the tables from the executables
"""
import pathlib
import re
import subprocess
import sys

ROOT = pathlib.Path(__file__).resolve().parents[2]
PAGES = {
    "phm-feature": "feature.md",
    "phm-anomaly": "anomaly.md",
    "phm-prognostics": "prognostics.md",
    "phm-sequencer": "sequencer.md",
    "phm-ema-sim": "ema-sim.md",
    "phm-watch": "watch.md",
    "phm-dashboard": "dashboard.md",
}
BLOCK = re.compile(r"(<!-- config-keys: (?P<exe>[\w-]+) -->\n)(?P<table>.*?)(<!-- /config-keys -->)", re.S)


def main() -> int:
    if len(sys.argv) < 2:
        print(__doc__, file=sys.stderr)
        return 2
    bin_dir = pathlib.Path(sys.argv[1])
    update = "--update" in sys.argv[2:]
    bad = []
    for exe, page in PAGES.items():
        path = ROOT / "docs" / "services" / page
        text = path.read_text()
        blocks = [m for m in BLOCK.finditer(text) if m.group("exe") == exe]
        if len(blocks) != 1:
            bad.append(f"{path.relative_to(ROOT)}: {len(blocks)} '<!-- config-keys: {exe} -->' blocks, not 1")
            continue
        out = subprocess.run([str(bin_dir / exe), "--config-keys"], capture_output=True, text=True, check=True).stdout
        m = blocks[0]
        if m.group("table") == out:
            continue
        if update:
            path.write_text(text[: m.start("table")] + out + text[m.end("table") :])
            print(f"updated {path.relative_to(ROOT)}")
        else:
            bad.append(f"{path.relative_to(ROOT)}: the key table differs from `{exe} --config-keys` "
                       f"(tools/docs/config_keys.py BIN_DIR --update rewrites it)")
    for b in bad:
        print(b, file=sys.stderr)
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
