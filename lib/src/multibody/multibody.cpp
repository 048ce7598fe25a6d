#include "hstool/multibody/multibody.hpp"

#include <algorithm>
#include <cmath>

#include <Eigen/Dense>

#include "hstool/core/error.hpp"
#include "hstool/model/kinematics.hpp"
#include "multibody/multibody_impl.hpp"

namespace st = SimTK;

namespace hstool {

SimTK::Rotation toSim(const Eigen::Matrix3d& R) {
  st::Mat33 m;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) m(i, j) = R(i, j);
  SimTK::Rotation r;
  r.setRotationFromApproximateMat33(m);  // re-orthonormalizes rounding in user rpy/DH input
  return r;
}

SimTK::Transform toSim(const hstool::Transform& X) {
  SimTK::Transform out;
  out.updR() = toSim(X.R);
  out.updP() = toSim(X.p);
  return out;
}

Eigen::Matrix3d toEigen(const SimTK::Rotation& R) {
  Eigen::Matrix3d out;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) out(i, j) = R.asMat33()(i, j);
  return out;
}

Eigen::MatrixXd toEigen(const SimTK::Matrix& M) {
  Eigen::MatrixXd out(M.nrow(), M.ncol());
  for (int i = 0; i < M.nrow(); ++i)
    for (int j = 0; j < M.ncol(); ++j) out(i, j) = M(i, j);
  return out;
}

namespace {

SimTK::MassProperties massProps(double mass, const Eigen::Vector3d& com, const Inertia& I) {
  st::Mat33 m;
  Eigen::Matrix3d e = I.matrix();
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) m(i, j) = e(i, j);
  SimTK::Inertia Icom(m);
  return SimTK::MassProperties(mass, toSim(com), Icom.shiftFromMassCenter(toSim(com), mass));
}

}  // namespace

void gravityBodyForces(const st::SimbodyMatterSubsystem& matter, const st::State& s, const st::Vec3& g, st::Vector_<st::SpatialVec>& F) {
  const int nb = matter.getNumBodies();
  if (F.size() != nb) F.resize(nb);
  F[0] = st::SpatialVec(st::Vec3(0), st::Vec3(0));  // Ground
  for (st::MobilizedBodyIndex i(1); i < nb; ++i) {
    const st::MobilizedBody& mb = matter.getMobilizedBody(i);
    const st::MassProperties& mp = mb.getBodyMassProperties(s);
    st::Vec3 f = mp.getMass() * g;
    F[i] = st::SpatialVec((mb.getBodyRotation(s) * mp.getMassCenter()) % f, f);  // moment about the body origin
  }
}

st::Vector_<st::SpatialVec> gravityBodyForces(const st::SimbodyMatterSubsystem& matter, const st::State& s, const st::Vec3& g) {
  st::Vector_<st::SpatialVec> F;
  gravityBodyForces(matter, s, g, F);
  return F;
}

const st::MobilizedBody& MultibodyImpl::body(const std::string& link) const {
  if (link == "base") return baseBody;
  auto it = linkJoint.find(link);
  if (it == linkJoint.end()) throw AnalysisError("unknown link '" + link + "'");
  return joints[static_cast<size_t>(it->second)];
}

st::Vec3 MultibodyImpl::stationOnBody(const std::string& link, const Eigen::Vector3d& p) const {
  if (link == "base") return X_base_mount * toSim(p);
  return toSim(p);
}

void MultibodyImpl::addBaseNoSlipConstraint() {
  if (model.base.type != BaseType::DiffDrive) throw AnalysisError("addBaseNoSlipConstraint: the base is not a diff-drive base");
  // case body = the base: the base's material point at its origin and the ground's point coincident
  // with it have the same velocity along the base y axis, i.e. v_origin . y_base = 0
  st::Constraint::NoSlip1D(baseBody, st::Vec3(0), st::UnitVec3(st::YAxis), matter.updGround(), baseBody);
}

st::Constraint MultibodyImpl::addDriveRotor(size_t j, st::MobilizedBody& rotor_out) {
  const double B = model.joints.at(j).drive->reflected_inertia;
  // The rotor's centre is on its fixed axis, so gravity does no work on it; its mass is immaterial.
  st::Body::Rigid body(st::MassProperties(1.0, st::Vec3(0), st::Inertia(B, B, B)));
  st::MobilizedBody::Pin rotor(matter.updGround(), st::Transform(), body, st::Transform());
  st::Vector c(3);
  c[0] = 1, c[1] = -1, c[2] = 0;  // f(q_j, q_rotor) = q_j - q_rotor = 0
  const std::vector<st::MobilizedBodyIndex> bodies{joints[j].getMobilizedBodyIndex(), rotor.getMobilizedBodyIndex()};
  const std::vector<st::MobilizerQIndex> qs{st::MobilizerQIndex(0), st::MobilizerQIndex(0)};
  rotor_out = rotor;
  return st::Constraint::CoordinateCoupler(matter, new st::Function::Linear(c), bodies, qs);
}

void MultibodyImpl::finalize() {
  system.realizeTopology();
  state = system.getDefaultState();
  system.realizeModel(state);
  const int nu = state.getNU();
  coordNames.assign(static_cast<size_t>(nu), "");
  baseU.clear();
  if (model.base.moving()) {
    int u0 = baseBody.getFirstUIndex(state);
    std::vector<std::string> names;
    switch (model.base.type) {
      case BaseType::Slider:
        names = {"base_s"};
        break;
      case BaseType::FreeFloating:
        names = {"base_wx", "base_wy", "base_wz", "base_vx", "base_vy", "base_vz"};
        break;
      default:
        names = {"base_yaw", "base_x", "base_y"};
        break;  // Simbody Planar: [theta_z, x, y]
    }
    for (size_t k = 0; k < names.size(); ++k) {
      coordNames[static_cast<size_t>(u0) + k] = names[k];
      baseU.push_back(u0 + static_cast<int>(k));
    }
  }
  nu_robot = static_cast<int>(baseU.size() + joints.size() + wheels.size());
  jointU.clear();
  for (size_t j = 0; j < joints.size(); ++j) {
    int u = joints[j].getFirstUIndex(state);
    jointU.push_back(u);
    coordNames[static_cast<size_t>(u)] = model.joints[j].name;
  }
  for (size_t w = 0; w < wheels.size(); ++w)
    coordNames[static_cast<size_t>(wheels[w].getFirstUIndex(state))] = model.base.reaction_wheels[w].name;
  topologyRealized = true;
  system.realize(state, st::Stage::Velocity);  // queries are valid from the start (q = 0)
}

Multibody::Multibody(const RobotModel& model, const std::function<void(MultibodyImpl&)>& extend)
    : impl_(std::make_unique<MultibodyImpl>(model)) {
  MultibodyImpl& m = *impl_;
  st::Force::UniformGravity(m.forces, m.matter, toSim(model.gravity));
  st::MobilizedBody& ground = m.matter.updGround();
  const Base& b = model.base;
  if (!b.moving()) {
    m.baseBody = ground;
  } else {
    st::Body::Rigid body(massProps(b.mass, b.com, b.inertia));
    switch (b.type) {
      case BaseType::Slider: {
        SimTK::Transform X(SimTK::Rotation(st::UnitVec3(toSim(b.slider_axis)), st::XAxis), st::Vec3(0));
        m.baseBody = st::MobilizedBody::Slider(ground, X, body, X);
        break;
      }
      case BaseType::FreeFloating:
        m.baseBody = st::MobilizedBody::Free(ground, body);
        break;
      default:
        m.baseBody = st::MobilizedBody::Planar(ground, body);
        break;
    }
  }
  m.X_base_mount = toSim(b.mount);
  for (size_t j = 0; j < model.joints.size(); ++j) {
    const Joint& J = model.joints[j];
    const Link& L = model.links[static_cast<size_t>(model.linkIndex(J.child))];
    st::MobilizedBody parent = J.parent == "base" ? m.baseBody : m.joints[static_cast<size_t>(m.linkJoint.at(J.parent))];
    SimTK::Transform X_parent_origin = (J.parent == "base" ? m.X_base_mount : SimTK::Transform()) * toSim(J.origin);
    // Pin rotates about z of F/M; Slider translates along x: rotate that axis onto the joint axis.
    SimTK::Rotation Ra(st::UnitVec3(toSim(J.axis)),
                       J.type == JointType::Revolute ? st::CoordinateAxis(st::ZAxis) : st::CoordinateAxis(st::XAxis));
    SimTK::Transform X_PF = X_parent_origin * SimTK::Transform(Ra, st::Vec3(0));
    SimTK::Transform X_BM = ~toSim(J.post) * SimTK::Transform(Ra, st::Vec3(0));
    st::Body::Rigid body(massProps(L.mass, L.com, L.inertia));
    if (J.type == JointType::Revolute)
      m.joints.push_back(st::MobilizedBody::Pin(parent, X_PF, body, X_BM));
    else
      m.joints.push_back(st::MobilizedBody::Slider(parent, X_PF, body, X_BM));
    m.linkJoint[J.child] = static_cast<int>(j);
  }
  for (const auto& w : b.reaction_wheels) {
    Inertia I;
    I.ixx = I.iyy = w.transverse_inertia;
    I.izz = w.spin_inertia;
    st::Body::Rigid body(massProps(w.mass, Eigen::Vector3d::Zero(), I));
    SimTK::Transform X_PF(SimTK::Rotation(st::UnitVec3(toSim(w.axis)), st::ZAxis), toSim(w.xyz));
    m.wheels.push_back(st::MobilizedBody::Pin(m.baseBody, X_PF, body, SimTK::Transform()));
  }
  if (extend) extend(m);
  m.finalize();
}

Multibody::~Multibody() = default;

const RobotModel& Multibody::model() const { return impl_->model; }
int Multibody::nu() const { return impl_->state.getNU(); }
int Multibody::nuRobot() const { return impl_->nu_robot; }
const std::vector<std::string>& Multibody::coordinateNames() const { return impl_->coordNames; }
int Multibody::jointU(int joint) const { return impl_->jointU.at(static_cast<size_t>(joint)); }
std::vector<int> Multibody::baseU() const { return impl_->baseU; }

void Multibody::setArmQ(const Eigen::VectorXd& q) {
  MultibodyImpl& m = *impl_;
  if (static_cast<size_t>(q.size()) != m.joints.size())
    throw AnalysisError("setArmQ: expected " + std::to_string(m.joints.size()) + " joint values");
  for (size_t j = 0; j < m.joints.size(); ++j) m.joints[j].setOneQ(m.state, 0, q[static_cast<Eigen::Index>(j)]);
  m.system.realize(m.state, st::Stage::Position);
}

void Multibody::setState(const RobotState& s) {
  MultibodyImpl& m = *impl_;
  for (size_t j = 0; j < m.joints.size(); ++j) {
    m.joints[j].setOneQ(m.state, 0, s.q[static_cast<Eigen::Index>(j)]);
    m.joints[j].setOneU(m.state, 0, s.qdot[static_cast<Eigen::Index>(j)]);
  }
  const Base& b = m.model.base;
  if (b.moving()) {
    switch (b.type) {
      case BaseType::Slider:
        m.baseBody.setOneQ(m.state, 0, s.base_x);
        m.baseBody.setOneU(m.state, 0, s.base_vx);
        break;
      case BaseType::FreeFloating:
        m.baseBody.setQToFitTransform(m.state, SimTK::Transform(SimTK::Rotation(s.base_yaw, st::ZAxis), st::Vec3(s.base_x, s.base_y, 0)));
        m.baseBody.setUToFitVelocity(m.state, st::SpatialVec(st::Vec3(0, 0, s.base_wz), st::Vec3(s.base_vx, s.base_vy, 0)));
        break;
      default:
        m.baseBody.setOneQ(m.state, 0, s.base_yaw);
        m.baseBody.setOneQ(m.state, 1, s.base_x);
        m.baseBody.setOneQ(m.state, 2, s.base_y);
        m.baseBody.setOneU(m.state, 0, s.base_wz);
        m.baseBody.setOneU(m.state, 1, s.base_vx);
        m.baseBody.setOneU(m.state, 2, s.base_vy);
        break;
    }
  }
  m.system.realize(m.state, st::Stage::Velocity);
}

Eigen::Vector3d Multibody::pointInWorld(const std::string& link, const Eigen::Vector3d& p) const {
  const MultibodyImpl& m = *impl_;
  return toEigen(m.body(link).findStationLocationInGround(m.state, m.stationOnBody(link, p)));
}

Eigen::Vector3d Multibody::pointVelocityInWorld(const std::string& link, const Eigen::Vector3d& p) const {
  const MultibodyImpl& m = *impl_;
  return toEigen(m.body(link).findStationVelocityInGround(m.state, m.stationOnBody(link, p)));
}

Eigen::Matrix3d Multibody::linkRotation(const std::string& link) const {
  const MultibodyImpl& m = *impl_;
  SimTK::Rotation R = m.body(link).getBodyRotation(m.state);
  if (link == "base") R = R * m.X_base_mount.R();
  return toEigen(R);
}

Eigen::Vector3d Multibody::worldToArmBase(const Eigen::Vector3d& pw) const {
  const MultibodyImpl& m = *impl_;
  SimTK::Transform X_GM = m.baseBody.getBodyTransform(m.state) * m.X_base_mount;
  return toEigen(~X_GM * toSim(pw));
}

Eigen::Vector3d Multibody::toolInWorld() const {
  const auto& t = impl_->model.tool;
  if (!t) throw AnalysisError("the robot has no tool point");
  return pointInWorld(t->link, t->offset.p);
}

std::optional<double> effectiveMass(const Eigen::MatrixXd& M, const Eigen::MatrixXd& J, const Eigen::Vector3d& u,
                                    const Eigen::MatrixXd& N) {
  if (N.cols() == 0) return std::nullopt;
  const Eigen::MatrixXd JA = J * allowedInverseMass(M, N);
  return effectiveMassFromMobility(JA * J.transpose(), u);
}

Eigen::MatrixXd allowedInverseMass(const Eigen::MatrixXd& M, const Eigen::MatrixXd& N) {
  if (N.cols() == 0) return Eigen::MatrixXd::Zero(M.rows(), M.cols());  // nothing moves
  const Eigen::MatrixXd Mn = N.transpose() * M * N;                     // the mass matrix of the allowed motions
  return N * Mn.ldlt().solve(N.transpose());
}

std::optional<double> effectiveMassFromMobility(const Eigen::Matrix3d& point_mobility, const Eigen::Vector3d& u) {
  const double inv = u.dot(point_mobility * u);  // u^T J N (N^T M N)^-1 N^T J^T u
  if (!(inv > 1e-12)) return std::nullopt;
  return 1.0 / inv;
}

bool Multibody::baseHasNoSlip() const { return impl_->model.base.type == BaseType::DiffDrive; }

Eigen::Matrix<double, 3, 2> diffDriveMap(double yaw) {
  Eigen::Matrix<double, 3, 2> P = Eigen::Matrix<double, 3, 2>::Zero();  // rows [yaw, x, y], columns (v, omega)
  P(1, 0) = std::cos(yaw);
  P(2, 0) = std::sin(yaw);
  P(0, 1) = 1;
  return P;
}

Eigen::MatrixXd Multibody::diffDriveBasis() const {
  const MultibodyImpl& m = *impl_;
  if (!baseHasNoSlip()) throw AnalysisError("diffDriveBasis: the base is not a diff-drive base");
  const double yaw = m.baseBody.getOneQ(m.state, 0);  // Simbody Planar: q = [yaw, x, y], u = q'
  const Eigen::Matrix<double, 3, 2> P = diffDriveMap(yaw);
  Eigen::MatrixXd B = Eigen::MatrixXd::Zero(m.state.getNU(), 2);
  for (int k = 0; k < 3; ++k) B.row(m.baseU[static_cast<size_t>(k)]) = P.row(k);
  return B;
}

Eigen::MatrixXd Multibody::allowedVelocities(const std::vector<int>& free) const {
  const MultibodyImpl& m = *impl_;
  const int nu = m.state.getNU();
  auto listed = [&](int u) { return std::find(free.begin(), free.end(), u) != free.end(); };
  size_t nbase = 0;
  for (int u : m.baseU) nbase += listed(u) ? 1 : 0;
  const bool noslip = baseHasNoSlip() && nbase > 0;
  if (noslip && nbase != m.baseU.size()) throw AnalysisError("allowedVelocities: a diff-drive base moves with all its mobilities or none");
  std::vector<int> unit;
  for (int u : free)
    if (!(noslip && std::find(m.baseU.begin(), m.baseU.end(), u) != m.baseU.end()) && std::find(unit.begin(), unit.end(), u) == unit.end())
      unit.push_back(u);
  Eigen::MatrixXd N = Eigen::MatrixXd::Zero(nu, static_cast<Eigen::Index>(unit.size()) + (noslip ? 2 : 0));
  for (size_t k = 0; k < unit.size(); ++k) N(unit[k], static_cast<Eigen::Index>(k)) = 1;
  if (noslip) N.rightCols(2) = diffDriveBasis();
  return N;
}

void Multibody::requireInertiaAboutFreeJoints(const std::vector<int>& free_u, const std::string& role) const {
  const MultibodyImpl& m = *impl_;
  const RobotModel& r = m.model;
  st::Matrix M;
  bool have = false;
  for (size_t j = 0; j < m.joints.size(); ++j) {
    const int u = m.jointU[j];
    if (std::find(free_u.begin(), free_u.end(), u) == free_u.end()) continue;
    if (!have) {
      m.matter.calcM(m.state, M);
      have = true;
    }
    if (M(u, u) > 1e-12) continue;
    throwNoInertiaAbout(r, j, role);
  }
}

std::optional<double> Multibody::effectiveMassAt(const std::string& link, const Eigen::Vector3d& p, const Eigen::Vector3d& u,
                                                 const std::vector<int>& locked_joints, bool base_free) const {
  return effectiveMass(massMatrix(), stationJacobian(link, p), u, effectiveMassBasis(locked_joints, base_free));
}

Eigen::MatrixXd Multibody::effectiveMassBasis(const std::vector<int>& locked_joints, bool base_free) const {
  std::vector<int> free;
  const MultibodyImpl& m = *impl_;
  for (size_t j = 0; j < m.joints.size(); ++j)
    if (std::find(locked_joints.begin(), locked_joints.end(), static_cast<int>(j)) == locked_joints.end()) free.push_back(m.jointU[j]);
  requireInertiaAboutFreeJoints(free, "free (not locked) for this effective mass");
  if (base_free) free.insert(free.end(), m.baseU.begin(), m.baseU.end());
  for (const auto& w : m.wheels) free.push_back(w.getFirstUIndex(m.state));
  return allowedVelocities(free);
}

Eigen::VectorXd Multibody::velocities() const {
  const st::Vector& u = impl_->state.getU();
  Eigen::VectorXd out(u.size());
  for (int i = 0; i < u.size(); ++i) out[i] = u[i];
  return out;
}

Eigen::MatrixXd Multibody::rigidMassMatrix() const {
  st::Matrix M;
  impl_->matter.calcM(impl_->state, M);
  return toEigen(M).topLeftCorner(nuRobot(), nuRobot());
}

Eigen::MatrixXd Multibody::massMatrix(const std::vector<bool>& engaged) const {
  Eigen::MatrixXd M = rigidMassMatrix();
  const RobotModel& r = impl_->model;
  for (size_t j = 0; j < r.joints.size(); ++j)
    if (j < engaged.size() && engaged[j] && r.joints[j].drive)
      M(impl_->jointU[j], impl_->jointU[j]) += r.joints[j].drive->reflected_inertia;
  return M;
}

Eigen::MatrixXd Multibody::massMatrix() const { return massMatrix(drivesEngagedByMode(impl_->model)); }

Eigen::MatrixXd Multibody::stationJacobian(const std::string& link, const Eigen::Vector3d& p) const {
  const MultibodyImpl& m = *impl_;
  st::Matrix JS;
  m.matter.calcStationJacobian(m.state, m.body(link).getMobilizedBodyIndex(), m.stationOnBody(link, p), JS);
  return toEigen(JS);
}

Eigen::MatrixXd Multibody::frameJacobian(const std::string& link, const Eigen::Vector3d& p) const {
  const MultibodyImpl& m = *impl_;
  return frameJacobianVW(m.matter, m.state, m.body(link).getMobilizedBodyIndex(), m.stationOnBody(link, p));
}

Eigen::MatrixXd frameJacobianVW(const st::SimbodyMatterSubsystem& matter, const st::State& s, st::MobilizedBodyIndex b,
                                const st::Vec3& station) {
  st::Matrix JF;
  matter.calcFrameJacobian(s, b, station, JF);
  Eigen::MatrixXd j = toEigen(JF);  // rows [w; v]
  Eigen::MatrixXd out(6, j.cols());
  out.topRows(3) = j.bottomRows(3);
  out.bottomRows(3) = j.topRows(3);
  return out;
}

Eigen::VectorXd Multibody::gravityTorques() const {
  const MultibodyImpl& m = *impl_;
  st::Vector f;
  m.matter.multiplyBySystemJacobianTranspose(m.state, gravityBodyForces(m.matter, m.state, toSim(m.model.gravity)), f);
  Eigen::VectorXd tau(f.size());
  for (int i = 0; i < f.size(); ++i) tau[i] = -f[i];
  return tau;
}

std::vector<Eigen::Matrix<double, 6, 1>> Multibody::jointReactions() const {
  // Static equilibrium of each joint's subtree (the child link and everything outboard of it):
  // the joint transmits the wrench that balances the subtree's weight.
  const MultibodyImpl& m = *impl_;
  const RobotModel& r = m.model;
  const size_t n = r.joints.size();
  const Eigen::Vector3d g = r.gravity;
  std::vector<Eigen::Matrix<double, 6, 1>> out(n);
  for (size_t j = 0; j < n; ++j) {
    Eigen::Vector3d pj = toEigen(m.joints[j].getParentMobilizedBody().getBodyTransform(m.state) * m.joints[j].getInboardFrame(m.state).p());
    Eigen::Vector3d F = Eigen::Vector3d::Zero(), M = Eigen::Vector3d::Zero();
    for (size_t k = 0; k < n; ++k) {
      // k is in j's subtree if walking parents from k reaches j.
      size_t c = k;
      bool in = false;
      while (true) {
        if (c == j) {
          in = true;
          break;
        }
        const std::string& p = r.joints[c].parent;
        if (p == "base") break;
        c = static_cast<size_t>(m.linkJoint.at(p));
      }
      if (!in) continue;
      const Link& L = r.links[static_cast<size_t>(r.linkIndex(r.joints[k].child))];
      Eigen::Vector3d com = toEigen(m.joints[k].findStationLocationInGround(m.state, toSim(L.com)));
      F -= L.mass * g;
      M -= (com - pj).cross(L.mass * g);
    }
    out[j] << F, M;
  }
  return out;
}

}  // namespace hstool
