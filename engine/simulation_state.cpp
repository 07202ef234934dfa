// The case identity and the state carried from one step to the next, for checkpoints.
#include <algorithm>
#include <cstdio>
#include <cstring>
#include <string>
#include <type_traits>

#include "engine/checkpoint.hpp"
#include "engine/simulation.hpp"

namespace ibsph {

// RigidBody's carried state must be saved by put_body / get_body; this trips when its size
// changes so that a new member is not forgotten. (The motion and the start are part of the case,
// compared through describe_case(), not carried state.) The parameters need no such guard: describe_case() takes
// every one of them from fluid_parameter_table().
static_assert(sizeof(RigidBody) == 384, "RigidBody changed: update put_body() / get_body()");

namespace {

std::string fmt(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

}  // namespace

std::vector<std::pair<std::string, double>> Simulation::describe_case() const {
  std::vector<std::pair<std::string, double>> d;
  append_numbers(fluid_parameter_table(), params_, "", d);
  const std::vector<std::pair<std::string, double>> layout{
      {"domain.x_min", domain_.x_min},
      {"domain.x_max", domain_.x_max},
      {"domain.y_min", domain_.y_min},
      {"domain.y_max", domain_.y_max},
      {"domain.periodic_x", domain_.periodic_x ? 1.0 : 0.0},
      {"domain.periodic_y", domain_.periodic_y ? 1.0 : 0.0},
      {"walls", double(walls_.size())},
      {"contact_planes", double(contact_planes_.size())},
      {"bodies", double(bodies_.size())},
  };
  d.insert(d.end(), layout.begin(), layout.end());
  for (std::size_t k = 0; k < walls_.size(); ++k) {
    d.emplace_back("wall " + std::to_string(k) + " velocity.x", walls_[k].velocity.x);
    d.emplace_back("wall " + std::to_string(k) + " velocity.y", walls_[k].velocity.y);
  }
  for (std::size_t k = 0; k < contact_planes_.size(); ++k) {
    const auto& c = contact_planes_[k];
    const std::string name = "contact plane " + std::to_string(k);
    d.emplace_back(name + " point.x", c.point.x);
    d.emplace_back(name + " point.y", c.point.y);
    d.emplace_back(name + " normal.x", c.normal.x);
    d.emplace_back(name + " normal.y", c.normal.y);
  }
  if (!open_boundaries_.empty()) d.emplace_back("open boundaries", double(open_boundaries_.size()));
  for (std::size_t k = 0; k < open_boundaries_.size(); ++k) {
    const auto& b = open_boundaries_[k];
    const std::string name = "open boundary " + std::to_string(k);
    d.emplace_back(name + " kind", double(static_cast<int>(b.kind)));
    d.emplace_back(name + " side", double(static_cast<int>(b.side)));
    d.emplace_back(name + " position", b.position);
    d.emplace_back(name + " span_min", b.span_min);
    d.emplace_back(name + " span_max", b.span_max);
    d.emplace_back(name + " profile", double(static_cast<int>(b.profile)));
    d.emplace_back(name + " speed", b.speed);
    d.emplace_back(name + " ramp_time", b.ramp_time);
    d.emplace_back(name + " pressure", b.pressure);
    d.emplace_back(name + " layers", double(b.layers));
  }
  for (std::size_t k = 0; k < bodies_.size(); ++k) {
    const auto& b = bodies_[k];
    const std::string name = "body " + std::to_string(k);
    d.emplace_back(name + " density", b.density);
    d.emplace_back(name + " area", b.shape->area());
    d.emplace_back(name + " polar moment of area", b.shape->polar_moment_of_area());
    d.emplace_back(name + " motion", double(static_cast<int>(b.motion.kind)));
    d.emplace_back(name + " motion frequency", b.motion.frequency);
    d.emplace_back(name + " motion table rows", double(b.motion.table_t.size()));
  }
  return d;
}

namespace {

// The per-body values carried between steps, in checkpoint order.
void put_body(CheckpointWriter& out, const RigidBody& b) {
  static_assert(std::is_trivially_copyable_v<BodyState> && sizeof(BodyState) == 6 * sizeof(double));
  out.put(b.state);
  out.put(b.state_n);
  out.put(b.acceleration);
  out.put(b.angular_acceleration);
  out.put(b.force);
  out.put(b.torque);
  out.put(b.contact_force);
  out.put(b.contact_torque);
}

void get_body(CheckpointReader& in, RigidBody& b) {
  b.state = in.get<BodyState>();
  b.state_n = in.get<BodyState>();
  b.acceleration = in.get<Vec2>();
  b.angular_acceleration = in.get<double>();
  b.force = in.get<Vec2>();
  b.torque = in.get<double>();
  b.contact_force = in.get<Vec2>();
  b.contact_torque = in.get<double>();
}

}  // namespace

void Simulation::save_state(CheckpointWriter& out) const {
  const auto description = describe_case();
  out.put(uint64_t(description.size()));
  for (const auto& [name, value] : description) {
    out.put_string(name);
    out.put(value);
  }
  out.put(store_.size());
  out.put(store_.padded_size());
  const auto fields = store_.fields();
  out.put(uint64_t(std::count_if(fields.begin(), fields.end(), [](const auto& f) { return f.role == FieldRole::state; })));
  for (const auto& f : fields) {
    if (f.role != FieldRole::state) continue;
    out.put_string(f.name);
    out.put(f.type);
    switch (f.type) {
      case 'f': out.put_array(store_[FieldId<double>{f.index}]); break;
      case 'i': out.put_array(store_[FieldId<int32_t>{f.index}]); break;
      case 'u': out.put_array(store_[FieldId<uint8_t>{f.index}]); break;
      default: throw std::logic_error("save_state: field '" + f.name + "' of unknown type");
    }
  }
  for (const auto& b : bodies_) put_body(out, b);
  out.put(fluid_volume_target_);
  out.put(time_);
  out.put(dt_);
  out.put(min_pair_distance_);
  out.put(steps_);
  out.put(uint8_t(prepared_ ? 1 : 0));
  out.put(uint8_t(lists_ever_built_ ? 1 : 0));
  out.put(neighbour_builds_);
  if (!open_boundaries_.empty()) {  // the particle count changes: ids and the crossing totals
    out.put(next_id_);
    out.put(open_totals_);
  }
  if (params_.contact_friction > 0) {  // the friction's memory: each contact's tangential spring
    out.put(uint64_t(tangential_springs_.displacement.size()));
    for (const auto& [key, xi] : tangential_springs_.displacement) {
      out.put(std::get<0>(key));
      out.put(std::get<1>(key));
      out.put(std::get<2>(key));
      out.put(xi);
    }
  }
}

void Simulation::load_state(CheckpointReader& in) {
  // Everything is read and checked into copies first: a mismatch leaves the simulation unchanged.
  const auto description = describe_case();
  const auto entries = in.get<uint64_t>();
  if (entries != description.size()) {
    in.fail("describes a case with " + std::to_string(entries) + " parameters; this one has " +
            std::to_string(description.size()) + " (another scenario or engine version?)");
  }
  for (const auto& [name, value] : description) {
    const std::string stored_name = in.get_string();
    const auto stored = in.get<double>();
    if (stored_name != name) in.fail("parameter '" + stored_name + "' where this case has '" + name + "'");
    if (std::memcmp(&stored, &value, sizeof value) != 0) {
      in.fail("was written with " + name + " = " + fmt(stored) + "; this case has " + fmt(value));
    }
  }
  const auto n = in.get<int32_t>();
  const auto padded = in.get<int32_t>();
  // With open boundaries the count changes in a run; otherwise it is the case's.
  if (open_boundaries_.empty() && (n != store_.size() || padded != store_.padded_size())) {
    in.fail("holds " + std::to_string(n) + " particles; this case has " + std::to_string(store_.size()));
  }
  if (n < 0) in.fail("holds a negative particle count " + std::to_string(n));
  ParticleStore restored = store_;
  restored.resize(n);
  if (padded != restored.padded_size()) {
    in.fail("holds " + std::to_string(padded) + " padded entries for " + std::to_string(n) + " particles; this engine pads to " +
            std::to_string(restored.padded_size()));
  }
  const auto fields = restored.fields();
  const auto state_fields =
      uint64_t(std::count_if(fields.begin(), fields.end(), [](const auto& f) { return f.role == FieldRole::state; }));
  if (const auto stored = in.get<uint64_t>(); stored != state_fields) {
    in.fail("holds " + std::to_string(stored) + " particle state fields; this engine has " +
            std::to_string(state_fields));
  }
  for (const auto& f : fields) {
    if (f.role != FieldRole::state) continue;
    const std::string name = in.get_string();
    const char type = in.get<char>();
    if (name != f.name || type != f.type) {
      in.fail("particle field '" + name + "' (" + type + ") where this engine has '" + f.name + "' (" + f.type + ")");
    }
    const std::string what = "particle field '" + f.name + "'";
    switch (f.type) {
      case 'f': in.get_array(restored[FieldId<double>{f.index}], what); break;
      case 'i': in.get_array(restored[FieldId<int32_t>{f.index}], what); break;
      case 'u': in.get_array(restored[FieldId<uint8_t>{f.index}], what); break;
      default: throw std::logic_error("load_state: field '" + f.name + "' of unknown type");
    }
  }
  std::vector<RigidBody> bodies = bodies_;
  for (auto& b : bodies) get_body(in, b);
  const auto fluid_volume_target = in.get<double>();
  const auto time = in.get<double>();
  const auto dt = in.get<double>();
  const auto min_pair_distance = in.get<double>();
  const auto steps = in.get<int64_t>();
  const auto prepared = in.get<uint8_t>();
  const auto lists_ever_built = in.get<uint8_t>();
  const auto neighbour_builds = in.get<int64_t>();
  int32_t next_id = next_id_;
  OpenBoundaryTotals open_totals = open_totals_;
  if (!open_boundaries_.empty()) {
    next_id = in.get<int32_t>();
    open_totals = in.get<OpenBoundaryTotals>();
  }
  TangentialSprings springs;
  if (params_.contact_friction > 0) {
    const auto contacts = in.get<uint64_t>();
    for (uint64_t c = 0; c < contacts; ++c) {
      const auto a = in.get<int32_t>();
      const auto b = in.get<int32_t>();
      const auto corner = in.get<int32_t>();
      const auto xi = in.get<double>();
      const auto body_count = int32_t(bodies.size());
      if (a < 0 || a >= body_count || b >= body_count || (b >= 0 && b <= a) ||
          (b < 0 && -1 - b >= int32_t(contact_planes_.size())) || (b < 0 && corner < -1))
        in.fail("holds a friction spring between " + std::to_string(a) + " and " + std::to_string(b) +
                ", not a body pair or a body and a contact plane of this case");
      springs.displacement.emplace(TangentialSprings::Key{a, b, corner}, xi);
    }
  }
  store_ = std::move(restored);
  next_id_ = next_id;
  open_totals_ = open_totals;
  bodies_ = std::move(bodies);
  fluid_volume_target_ = fluid_volume_target;
  time_ = time;
  dt_ = dt;
  min_pair_distance_ = min_pair_distance;
  steps_ = steps;
  prepared_ = prepared != 0;
  lists_ever_built_ = lists_ever_built != 0;
  lists_current_ = false;  // the next step lists again from the restored build positions
  force_rebuild_ = false;
  neighbour_builds_ = neighbour_builds;
  ib_.drop_lists();  // they belong to the particles before the restore
  tangential_springs_ = std::move(springs);
  contact_step_ = -1;  // the restored bodies get their contact forces at the next stage
}

}  // namespace ibsph
