"""The C path planner (runtime/c/gantrytau_path.c) through the C library's binding: the same
trajectories as gantrytau.path.planner's, which names the move and field of a path it refuses."""
from __future__ import annotations

import ctypes

from gantrytau.core import abi
from gantrytau.kinematics import c_backend
from gantrytau.kinematics.c_backend import STRUCTURES, CLibrary
from gantrytau.path.planner import make_trajectory
from gantrytau.path.program import PathProgramError

_PATH_OPTIONS, _PATH = STRUCTURES["gt_path_options"], STRUCTURES["gt_path"]


class CTrajectory:
    """A path planned by the C planner; evaluate(t) as gantrytau.path.planner's trajectories."""

    def __init__(self, program, seed_compatible=None, tstep=0.01, library: CLibrary | None = None):
        self._library = library = (c_backend.default() if library is None else library).library
        use_seed = program.seed_compatible if seed_compatible is None else seed_compatible
        try:
            if any(len(m) != 7 for m in program.moves):
                raise ValueError("a move has 7 values")
            moves = ((ctypes.c_double * 7) * len(program.moves))(*[(ctypes.c_double * 7)(*m) for m in program.moves])
            options = _PATH_OPTIONS(program.ori_speed, program.ori_accel, program.max_accel, int(use_seed), tstep)
            loops = ctypes.c_int(program.loops).value
            if loops != program.loops:
                raise ValueError("loops beyond an int")
        except (TypeError, ValueError, OverflowError):
            status = abi.STATUS["invalid_input"]   # what C cannot even be given
        else:
            self._path = _PATH()
            status = library.gt_path_plan(moves, len(program.moves), loops, ctypes.byref(options),
                                          ctypes.byref(self._path))
        if status != 0:
            # the Python planner checks the same in the same arithmetic, and names the move and field
            reason = ""
            try:
                make_trajectory(program, use_seed, tstep)
            except PathProgramError as error:
                reason = ": " + str(error).removeprefix(f"{program.name}: ")
            raise PathProgramError(f"{program.name}: the C planner refused the path "
                                   f"({abi.STATUS_NAMES[status]}){reason}")
        self.total_time = self._path.total_time
        self.clipped_zones = self._path.clipped_zones
        self.slowed_moves = self._path.slowed_moves
        self._pose, self._velocity, self._acceleration = ((ctypes.c_double * 5)() for _ in range(3))
        self._move = ctypes.c_int()

    def evaluate(self, t):
        """(pose, velocity, acceleration) at t; a ValueError for a t that is not finite."""
        status = self._library.gt_path_evaluate(ctypes.byref(self._path), float(t), self._pose, self._velocity,
                                             self._acceleration, ctypes.byref(self._move))
        if status != 0:
            raise ValueError(f"gt_path_evaluate at t = {t!r}: {abi.STATUS_NAMES[status]}")
        return tuple(self._pose), tuple(self._velocity), tuple(self._acceleration)

    def move_at(self, t):
        self.evaluate(t)
        return self._move.value
