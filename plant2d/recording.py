"""What `seqplan run --plant plant2d --snapshot FILE.png --record FILE.gif` keeps of a run.

The plant calls `frame` after each frame it steps; one scene in `every_steps` world steps goes
into the animation, and the last frame of the run becomes the snapshot. The files' folders are
checked before the run starts, so a long run is not lost to a mistyped path at its end.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import TYPE_CHECKING

if TYPE_CHECKING:  # the command line reads RECORD_EVERY without loading Pillow or pymunk
    from seqplan.plant2d.render_image import GifRecorder
    from seqplan.plant2d.world import World

RECORD_EVERY = 12
"""World steps between two frames of an animation: 0.1 s at the default 1/120 s step."""


def unwritable(path: str) -> str:
    """Why a picture could not be written to `path` at the end of a run ("" if it could)."""
    file = Path(path)
    if file.is_dir():
        return f"cannot write {file}: it is a folder"
    if not file.parent.is_dir():
        return f"cannot write {file}: the folder {file.parent} does not exist"
    if not os.access(file.parent, os.W_OK):
        return f"cannot write {file}: the folder {file.parent} is not writable"
    return ""


class Pictures:
    def __init__(
        self, snapshot: str | None, record: str | None, every_steps: int = RECORD_EVERY
    ) -> None:
        self.snapshot = None if snapshot is None else Path(snapshot)
        self.record = None if record is None else Path(record)
        self.every_steps = every_steps
        self._recorder: GifRecorder | None = None
        if record is not None:
            from seqplan.plant2d.render_image import GifRecorder

            self._recorder = GifRecorder()
        self._last = -every_steps

    def frame(self, world: World) -> None:
        if self._recorder is not None and world.steps - self._last >= self.every_steps:
            self._last = world.steps
            self._recorder.add(world.scene())

    def save(self, world: World) -> None:
        """The snapshot (the last frame) and the animation, which ends on that frame too."""
        from seqplan.plant2d.render_image import draw_png

        scene = world.scene()
        if self.snapshot is not None:
            draw_png(scene, self.snapshot)
        if self._recorder is not None and self.record is not None:
            if world.steps != self._last:
                self._recorder.add(scene)
            self._recorder.save(self.record)
