"""Reading what the progress bar (``mpadrc._progress``, tqdm's text) wrote: each frame or line as
(phase, done, total, stage name or None).

A terminal gets tqdm's redraws (``\\r`` before each frame, spaces after a shorter one, a newline at the end); a
pipe or file gets one plain line per stage or tenth.  Both are split into frames here; a frame that is not a bar
fails the test.
"""

from __future__ import annotations

import re

#: ``compute:  36%|###6      | 5/14 [00:12<00:20,  2.40s/stage, ESO: H(s), c0]`` (tqdm's default format with a
#: total: the rate has no comma, the postfix -- the stage's name -- follows the first comma after it).
FRAME = re.compile(r"(\w*): +\d+%\|[^|]*\| (\d+)/(\d+) \[[^,\]]*, [^,\]]*(?:, (.*))?\]")


def frames(text: str) -> list[tuple[str, int, int, str | None]]:
    """Every frame of ``text``, in order."""
    out = []
    for piece in re.split(r"[\r\n]", text):
        piece = piece.rstrip(" ")
        if piece:
            m = FRAME.fullmatch(piece)
            assert m, repr(piece)
            out.append((m.group(1), int(m.group(2)), int(m.group(3)), m.group(4)))
    return out
