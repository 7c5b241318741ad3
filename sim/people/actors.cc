#include "sim/people/actors.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "core/error.h"
#include "sim/people/human_motion.h"
#include "sim/people/humanoid.h"
#include "sim/people/person_schedule.h"
#include "sim/people/skinned_loader.h"
#include "sim/people/skinning.h"

namespace doe::sim {

namespace {

constexpr double kDegrees = std::numbers::pi / 180.0;

Eigen::Matrix3d RollPitchYaw(const Eigen::Vector3d& degrees) {
  const Eigen::Vector3d r = degrees * kDegrees;
  return (Eigen::AngleAxisd(r.z(), Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(r.y(), Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(r.x(), Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

Pose FloorPose(const Eigen::Vector2d& at, double heading, double height) {
  Pose pose = Pose::Identity();
  pose.linear() = Eigen::AngleAxisd(heading, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  pose.translation() = Eigen::Vector3d(at.x(), at.y(), height);
  return pose;
}

// The joint poses of `a` and `b` mixed with weight w of b: rotations slerped, translations lerped.
void BlendPoses(const AffineVector& a, const AffineVector& b, double w, AffineVector* out) {
  out->resize(a.size());
  const float wf = static_cast<float>(w);
  for (size_t j = 0; j < a.size(); ++j) {
    const Eigen::Quaternionf qa(a[j].linear()), qb(b[j].linear());
    Affine blended = Affine::Identity();
    blended.linear() = qa.slerp(wf, qb).toRotationMatrix();
    blended.translation() = (1.0f - wf) * a[j].translation() + wf * b[j].translation();
    (*out)[j] = blended;
  }
}

// The motions of a procedural person whose action changes (PersonSchedule): standing, walking and,
// for one who stands up, sitting; at each time the schedule's weights mix two of them.
struct ScheduledMotions {
  std::unique_ptr<PersonSchedule> schedule;
  std::unique_ptr<Animation> stand, walk, sit;
  double speed = 1;
};

// A skinned person: the animation drives the skeleton, the skin is deformed on the CPU each frame,
// and the whole person is placed by its path (walking), its fixed place, or its schedule.
class PersonActor final : public Actor {
 public:
  PersonActor(size_t object, const PersonDesc& desc, std::shared_ptr<const SkinnedMesh> mesh,
              std::unique_ptr<Animation> animation, const Pose& person_from_model, ScheduledMotions scheduled)
      : desc_(desc),
        mesh_(std::move(mesh)),
        animation_(std::move(animation)),
        person_from_model_(person_from_model),
        scheduled_(std::move(scheduled)) {
    object_ = object;
    if (desc_.action == PersonAction::kWalk) path_ = std::make_unique<FloorPath>(desc_.path);
  }

  void Stage(double t, Renderer* renderer) override {
    Pose world_from_person;
    if (scheduled_.schedule) {
      const PersonPhase phase = scheduled_.schedule->At(t);
      world_from_person = phase.world_from_person;
      if (phase.sit > 0) {
        scheduled_.sit->LocalPose(t, &local_);
        if (phase.sit < 1) {
          scheduled_.stand->LocalPose(t, &other_);
          BlendPoses(other_, local_, phase.sit, &local_);
        }
      } else if (phase.walk > 0) {
        scheduled_.walk->LocalPose(phase.walked / scheduled_.speed, &local_);
        if (phase.walk < 1) {
          scheduled_.stand->LocalPose(t, &other_);
          BlendPoses(other_, local_, phase.walk, &local_);
        }
      } else {
        scheduled_.stand->LocalPose(t, &local_);
      }
    } else {
      animation_->LocalPose(t, &local_);
      world_from_person = path_ ? path_->PoseAt(t) : FloorPose(desc_.position, desc_.yaw_deg * kDegrees, 0.0);
    }
    Skin(*mesh_, ForwardKinematics(mesh_->skeleton, local_), &deformed_);
    renderer->SetSurfaceVertices(object_, 0, deformed_.positions, deformed_.normals);
    renderer->SetObjectPose(object_, world_from_person * person_from_model_);
  }

 private:
  PersonDesc desc_;
  std::shared_ptr<const SkinnedMesh> mesh_;
  std::unique_ptr<Animation> animation_;
  Pose person_from_model_;
  ScheduledMotions scheduled_;
  std::unique_ptr<FloorPath> path_;
  AffineVector local_, other_;
  TriangleMesh deformed_;
};

// An object pushed ahead of a walking person: fixed in the pusher's floor frame.
class PushedActor final : public Actor {
 public:
  PushedActor(size_t object, const PersonDesc& pusher) : schedule_(pusher), object_desc_(*pusher.push) {
    object_ = object;
  }

  void Stage(double t, Renderer* renderer) override {
    Pose person_from_object = Pose::Identity();
    person_from_object.linear() = RollPitchYaw(object_desc_.rotation_deg);
    person_from_object.translation() = object_desc_.position;
    renderer->SetObjectPose(object_, schedule_.At(t).world_from_person * person_from_object);
  }

 private:
  PersonSchedule schedule_;
  ObjectDesc object_desc_;
};

bool IsScheduled(const PersonDesc& desc) {
  return desc.begin > 0 || desc.once || desc.stand_up.has_value() || desc.push.has_value();
}

class MoverActor final : public Actor {
 public:
  MoverActor(size_t object, const MoverDesc& desc) : desc_(desc), path_(desc.path) { object_ = object; }

  void Stage(double t, Renderer* renderer) override {
    Pose pose = path_.PoseAt(t, desc_.object.position.z());
    if (!desc_.face_path) pose.linear().setIdentity();
    pose.linear() = pose.linear() * RollPitchYaw(desc_.object.rotation_deg);
    renderer->SetObjectPose(object_, pose);
  }

 private:
  MoverDesc desc_;
  FloorPath path_;
};

std::unique_ptr<Actor> MakePerson(const PersonDesc& desc, World* world) {
  Object object;
  object.name = desc.name;
  object.class_name = "person";
  object.dynamic = true;
  std::shared_ptr<const SkinnedMesh> mesh;
  std::unique_ptr<Animation> animation;
  Pose person_from_model = Pose::Identity();
  ScheduledMotions scheduled;
  if (desc.procedural() && IsScheduled(desc)) {
    HumanoidOptions options;
    options.height = desc.height;
    options.build = desc.build;
    options.seed = desc.seed;
    mesh = std::make_shared<const SkinnedMesh>(MakeProceduralHumanoid(options));
    scheduled.schedule = std::make_unique<PersonSchedule>(desc);
    scheduled.speed = desc.path.speed;
    WalkOptions walk;
    walk.speed = desc.path.speed;
    walk.stride = desc.stride;
    scheduled.walk = MakeWalkAnimation(mesh->skeleton, walk);
    StandOptions stand;
    stand.seed = desc.seed;
    scheduled.stand = MakeStandAnimation(mesh->skeleton, stand);
    if (desc.action == PersonAction::kSit) {
      SitOptions sit;
      sit.gesture_amplitude = desc.gesture;
      sit.head_amplitude = desc.gesture;
      sit.seed = desc.seed;
      scheduled.sit = MakeSitAnimation(mesh->skeleton, sit);
    }
  } else if (desc.procedural()) {
    HumanoidOptions options;
    options.height = desc.height;
    options.build = desc.build;
    options.seed = desc.seed;
    mesh = std::make_shared<const SkinnedMesh>(MakeProceduralHumanoid(options));
    if (desc.action == PersonAction::kWalk) {
      WalkOptions walk;
      walk.speed = desc.path.speed;
      walk.stride = desc.stride;
      animation = MakeWalkAnimation(mesh->skeleton, walk);
    } else if (desc.action == PersonAction::kStand) {
      StandOptions stand;
      stand.turn_deg_per_s = desc.turn_deg_per_s;
      stand.seed = desc.seed;
      animation = MakeStandAnimation(mesh->skeleton, stand);
    } else {
      SitOptions sit;
      sit.gesture_amplitude = desc.gesture;
      sit.head_amplitude = desc.gesture;
      sit.seed = desc.seed;
      animation = MakeSitAnimation(mesh->skeleton, sit);
    }
  } else {
    auto model = std::make_shared<const SkinnedModel>(LoadSkinnedModel(desc.model_file, static_cast<float>(desc.scale)));
    animation = MakeClipAnimation(model, desc.clip, true, desc.time_scale);
    mesh = std::shared_ptr<const SkinnedMesh>(model, &model->mesh);
    person_from_model.linear() = RollPitchYaw(desc.rotation_deg);
  }
  Surface surface;
  surface.mesh = mesh->bind;
  surface.texture = mesh->texture;
  object.surfaces.push_back(std::move(surface));
  world->objects.push_back(std::move(object));
  return std::make_unique<PersonActor>(world->objects.size() - 1, desc, mesh, std::move(animation), person_from_model,
                                       std::move(scheduled));
}

}  // namespace

FloorPath::FloorPath(const FloorPathDesc& desc) : desc_(desc), points_(desc.points) {
  DOE_CHECK(points_.size() >= 2, "a floor path needs 2 points");
  if (desc_.loop) points_.push_back(points_.front());
  cumulative_.push_back(0.0);
  for (size_t i = 1; i < points_.size(); ++i) cumulative_.push_back(cumulative_.back() + (points_[i] - points_[i - 1]).norm());
  total_ = cumulative_.back();
  DOE_CHECK(total_ > 0, "a floor path needs length");
}

Eigen::Vector2d FloorPath::AlongPolyline(double d) const {
  d = std::clamp(d, 0.0, total_);
  const size_t i = static_cast<size_t>(std::upper_bound(cumulative_.begin(), cumulative_.end(), d) - cumulative_.begin());
  const size_t segment = std::min(std::max<size_t>(i, 1), points_.size() - 1);
  const double a = cumulative_[segment - 1], b = cumulative_[segment];
  const double alpha = b > a ? (d - a) / (b - a) : 0.0;
  return (1.0 - alpha) * points_[segment - 1] + alpha * points_[segment];
}

Eigen::Vector2d FloorPath::Position(double distance) const {
  if (desc_.loop) return AlongPolyline(distance - total_ * std::floor(distance / total_));
  const double period = 2.0 * total_;
  const double d = distance - period * std::floor(distance / period);
  return AlongPolyline(d <= total_ ? d : period - d);
}

double FloorPath::Heading(double distance) const {
  constexpr double kHalfWindow = 0.3;
  Eigen::Vector2d direction = Position(distance + kHalfWindow) - Position(distance - kHalfWindow);
  if (direction.norm() < 1e-6) direction = Position(distance + kHalfWindow) - Position(distance);
  if (direction.norm() < 1e-9) direction = Position(distance) - Position(distance - kHalfWindow);
  return std::atan2(direction.y(), direction.x());
}

Pose FloorPath::PoseAt(double t, double height) const {
  const double distance = desc_.start + desc_.speed * t;
  return FloorPose(Position(distance), Heading(distance), height);
}

std::unique_ptr<Actor> AddPerson(const PersonDesc& person, World* world) {
  try {
    return MakePerson(person, world);
  } catch (const InputError& e) {
    throw InputError(person.location.where + ": person '" + person.name + "': " + e.what());
  }
}

std::unique_ptr<Actor> MakePushedActor(size_t object, const PersonDesc& pusher) {
  DOE_CHECK(pusher.push.has_value(), "the person pushes nothing");
  return std::make_unique<PushedActor>(object, pusher);
}

std::unique_ptr<Actor> MakeMoverActor(size_t object, const MoverDesc& mover) {
  return std::make_unique<MoverActor>(object, mover);
}

}  // namespace doe::sim
