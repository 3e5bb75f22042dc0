"""Frame ids: the one number that names a frame in every per-frame output (the batch's ``frame``,
the metric's rows, result files, detections), shared by the data (which assigns them) and the
metrics (which store and group them).

With one dataset folder a frame's id is its frame number. With several, frame ``f`` of folder
``k`` (in the order given) is ``k * FOLDER_STRIDE + f`` (:func:`frame_id`), so ids never collide
and the folder (a test scene) of any id is known (:func:`folder_frame`). What reads ids back for
data of a known number of folders uses :func:`split_frame_id`, which applies both rules (so one
folder's frame numbers may exceed ``FOLDER_STRIDE``). Ids stay below
:data:`MAX_FRAME_ID`, the limit of the metric's float32 states, so at most :data:`MAX_FOLDERS`
folders.
"""

from __future__ import annotations

MAX_FRAME_ID = 2**24  # frame ids are stored in float32 states, exact below this
FOLDER_STRIDE = 100_000  # frame ids of folder k: k * FOLDER_STRIDE + frame (frames 0 .. 99,999)
MAX_FOLDERS = MAX_FRAME_ID // FOLDER_STRIDE  # 167


def frame_id(folder: int, frame: int) -> int:
    """The id of frame ``frame`` of folder ``folder``."""
    return folder * FOLDER_STRIDE + frame


def folder_frame(frame_id: int) -> tuple[int, int]:
    """``(folder, frame)`` of a frame id (the inverse of :func:`frame_id`)."""
    return divmod(int(frame_id), FOLDER_STRIDE)


def split_frame_id(frame_id: int, folders: int) -> tuple[int, int]:
    """``(folder, frame)`` of a frame id of data of ``folders`` dataset folders: with one folder
    the id is the frame number (folder 0), with several :func:`folder_frame`."""
    return folder_frame(frame_id) if folders > 1 else (0, int(frame_id))
