"""What a figure or the report records about the configuration it was made from.

A figure's PNG carries a text chunk `cylimpact:provenance` (JSON: figure, figure_hash,
config_hash, config_files; the PDF's Subject says the same); report.md starts with an HTML
comment holding the same JSON for the whole configuration.  `snakemake --report` compares these
with the current configuration before embedding anything (workflow/rules/common.smk).
"""

from __future__ import annotations

import json
import struct
import zlib
from pathlib import Path

PNG_KEY = "cylimpact:provenance"
_PNG_MAGIC = b"\x89PNG\r\n\x1a\n"
_MD_PREFIX = "<!-- cylimpact:provenance "


def png_metadata(provenance: dict) -> dict:
    """The `metadata` argument of matplotlib's savefig for a PNG."""
    return {PNG_KEY: json.dumps(provenance, sort_keys=True)}


def pdf_metadata(provenance: dict) -> dict:
    """The `metadata` argument of savefig for a PDF (and no creation date: identical reruns
    give identical files)."""
    return {"Subject": f"{PNG_KEY} {json.dumps(provenance, sort_keys=True)}", "CreationDate": None}


def read_png_provenance(path) -> dict:
    """The provenance JSON of a PNG written with `png_metadata`, or {} if it has none."""
    data = Path(path).read_bytes()
    if not data.startswith(_PNG_MAGIC):
        return {}
    pos = len(_PNG_MAGIC)
    while pos + 8 <= len(data):
        (length,), ctype = struct.unpack(">I", data[pos:pos + 4]), data[pos + 4:pos + 8]
        body = data[pos + 8:pos + 8 + length]
        pos += 12 + length
        if ctype == b"tEXt":
            k, _, v = body.partition(b"\0")
            text = v.decode("latin-1")
        elif ctype == b"zTXt":
            k, _, v = body.partition(b"\0")
            text = zlib.decompress(v[1:]).decode("latin-1")
        elif ctype == b"iTXt":
            k, _, rest = body.partition(b"\0")
            compressed, rest = rest[0], rest[2:]
            _lang, _, rest = rest.partition(b"\0")
            _tkey, _, v = rest.partition(b"\0")
            text = (zlib.decompress(v) if compressed else v).decode("utf-8")
        elif ctype == b"IEND":
            break
        else:
            continue
        if k.decode("latin-1") == PNG_KEY:
            try:
                return json.loads(text)
            except ValueError:
                return {}
    return {}


def report_header(provenance: dict) -> str:
    """The first line of report.md."""
    return f"{_MD_PREFIX}{json.dumps(provenance, sort_keys=True)} -->\n"


def read_report_provenance(path) -> dict:
    with open(path, encoding="utf-8") as fh:
        first = fh.readline()
    if not first.startswith(_MD_PREFIX):
        return {}
    try:
        return json.loads(first[len(_MD_PREFIX):].rsplit("-->", 1)[0])
    except ValueError:
        return {}
