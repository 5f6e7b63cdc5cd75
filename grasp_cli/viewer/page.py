"""The page of ``grasp view``: one HTML file with its style, its data and its scripts inside
(three.js too), so it opens from disk with no network."""

from __future__ import annotations

import html
import json
import re
from importlib import resources
from typing import Any

#: the three.js release bundled in assets/three.min.js
THREE_REVISION = "187"


def _asset(name: str) -> str:
    return (resources.files("grasp_cli.viewer") / "assets" / name).read_text(encoding="utf-8")


def render(document: dict[str, Any]) -> str:
    """The page for ``document`` (:func:`grasp_cli.viewer.scene.view_document`)."""
    data = json.dumps(document, ensure_ascii=False, separators=(",", ":"), allow_nan=False)
    data = data.replace("</", "<\\/")  # a string may not end the script element
    parts = {
        "__GENERATOR__": html.escape(document["generator"]),
        "__TITLE__": html.escape(f"{document['scenario']['name']}: grasp view"),
        "__STYLE__": _asset("viewer.css"),
        "__THREE_LICENSE__": _asset("three-LICENSE.txt").replace("*/", "* /"),
        "__THREE__": _asset("three.min.js").replace("</script", "<\\/script"),
        "__VIEWER__": _asset("viewer.js"),
        "__DATA__": data,
    }
    page = _asset("page.html").replace("r__THREE__", f"r{THREE_REVISION}")
    # one pass over the template: nothing put in is read again as a placeholder
    return re.sub(r"__[A-Z_]+__", lambda m: parts[m.group(0)], page)
