"""Learning from a robot's own recordings: ROS bags as the project's logs.

``sbl learn BAG`` reads a ROS 1 ``.bag``, a ROS 2 bag folder (sqlite3 or MCAP storage) or a ROS 2
storage file with `rosbags <https://gitlab.com/ternaris/rosbags>`_ (pure Python; ``pip install
'sbl[ros]'``). Camera frames become scenes through the project's perception, velocity commands
become named actions, and the two are aligned in time into a run the learner replays.

One module a job:

* :mod:`sbl.bags.topics`: opening a bag, choosing its image, command and range topics;
* :mod:`sbl.bags.decode`: messages as RGB images, range readings and actions;
* :mod:`sbl.bags.align`: the alignment of frames and commands (its docstring states the rule);
* :mod:`sbl.bags.convert`: the whole conversion, streamed, into :mod:`sbl.runlog` lines;
* :mod:`sbl.bags.command`: the ``sbl learn`` options and output for bags.

Nothing here imports rosbags until a bag is opened, so the package loads without it.
"""

from __future__ import annotations

from sbl.bags.align import AlignmentCounts, CommandRun, command_runs
from sbl.bags.convert import BagConversion, BagReport, BagSettings
from sbl.bags.decode import CommandThresholds
from sbl.bags.errors import BagError
from sbl.bags.topics import is_bag_path

__all__ = [
    "AlignmentCounts",
    "BagConversion",
    "BagError",
    "BagReport",
    "BagSettings",
    "CommandRun",
    "CommandThresholds",
    "command_runs",
    "is_bag_path",
]
