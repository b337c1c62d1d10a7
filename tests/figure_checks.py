"""What every figure must tell a reader about its solver (shared by the figure tests)."""

from __future__ import annotations

import re

MODAL_WORDS = re.compile(r"(?<![\w$])(N|n) ?=|modes per cylinder|refined|detection")


def all_text(fig) -> list[str]:
    """Every string a reader sees: suptitle, axis titles and labels, texts, legends, tick labels."""
    out = [fig._suptitle.get_text() if fig._suptitle else ""]
    for ax in fig.axes:
        out += [ax.get_title(loc) for loc in ("left", "center", "right")] + [ax.get_xlabel(), ax.get_ylabel()]
        out += [t.get_text() for t in ax.texts]
        out += [t.get_text() for t in ax.get_xticklabels() + ax.get_yticklabels()]
        leg = ax.get_legend()
        if leg is not None:
            out += [t.get_text() for t in leg.get_texts()] + [leg.get_title().get_text()]
    out += [t.get_text() for t in fig.texts]
    return out


def check_solver_named(fig, solver, h_text=None, allowed=()):
    """The title says which solver made the figure; a wave figure prints no N, n or detection
    (apart from the strings containing one of `allowed`, e.g. the note on why a modal panel has no
    wave analogue)."""
    title = fig._suptitle.get_text()
    if solver == "wave":
        assert "wave solver" in title and (h_text is None or h_text in title), title
        text = "\n".join(t for t in all_text(fig) if not any(a in t for a in allowed))
        bad = MODAL_WORDS.findall(text)
        assert not bad, f"modal vocabulary in a wave figure: {bad}"
    else:
        assert "modal method" in title, title
