// The full state of a run: what a checkpoint stores and a resume restores, bit for bit.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "shearcell/disc_state.h"

namespace shearcell {

/// A contact's history: the tangential and rolling springs (signed scalars along
/// t = z x n, physics.md) and the regime each took in the last force pass.
struct ContactSpring {
  std::int32_t i = 0, j = 0;  ///< i < j, row indices into DiscState
  double xi_t = 0;            ///< tangential spring
  double xi_r = 0;            ///< rolling spring
  std::uint8_t sliding = 0;   ///< tangential: 1 if the last pass took the kinetic branch
  std::uint8_t rolling_sliding = 0;
};

/// One contact's forces, for trajectories and distributions (computed on output steps).
struct ContactForce {
  std::int32_t i = 0, j = 0;
  double normal_force = 0;      ///< |f_n|
  double tangential_force = 0;  ///< f_t signed along t
  double rolling_torque = 0;    ///< tau_i of the rolling spring
  std::uint8_t sliding = 0;
};

/// The cell and its walls.
struct CellState {
  double lx = 0, ly = 0;                ///< periodic lengths (ly: cell height; walls: unused, 0)
  double lx_velocity = 0;               ///< barostat (isotropic compression): dL_x/dt
  double ly_velocity = 0;               ///< barostat: dL_y/dt
  double stress_xx = 0, stress_yy = 0;  ///< total stress of the last pass (barostat force)
  double le_offset = 0;                 ///< Lees-Edwards image offset, wrapped into [0, L_x)
  double shear_rate = 0;                ///< current imposed gamma_dot (0 outside shear)
  // walls
  double bottom_y = 0;              ///< centre line of the bottom wall discs
  double top_y = 0;                 ///< centre line of the top wall discs
  double top_vy = 0;                ///< vertical velocity of the top wall
  double top_x = 0;                 ///< horizontal displacement of the top wall since the start
  double top_vx = 0;                ///< horizontal velocity of the top wall
  double top_mass = 0;              ///< M_w
  double wall_fx = 0, wall_fy = 0;  ///< contact force of the grains on the top wall (last pass)
  double bottom_fx = 0, bottom_fy = 0;
};

/// Where the run is in its protocol and output schedule.
struct RunCursor {
  std::int64_t step = 0;  ///< steps of the run so far
  double time = 0;
  double strain = 0;  ///< accumulated shear strain of the run
  int stage_index = 0;
  std::int64_t stage_step = 0;  ///< steps into the current stage
  double stage_time = 0;
  double stage_strain = 0;
  std::int64_t observables_written = 0;  ///< records emitted so far
  std::int64_t frames_written = 0;       ///< frames emitted so far
  std::int64_t last_record_step = -1;    ///< step of the last record (a stage end adds no twin)
  double next_observables = 0;           ///< next output point, in the interval's unit
  double next_frame = 0;
  double next_checkpoint = 0;
  std::int32_t compress_phase = 0;  ///< compress: 0 closing at a fixed rate, 1 holding pressure
};

struct Snapshot {
  DiscState discs;
  std::vector<ContactSpring> springs;
  CellState cell;
  RunCursor cursor;
  double dt = 0;
  double t_c = 0;
  std::string rng_state;  ///< std::mt19937_64 state, as its stream text
};

}  // namespace shearcell
