#include "envs/mujoco/mj_world.hpp"

#include <cmath>
#include <cstdio>
#include <cstring>
#include <memory>
#include <mutex>

namespace ss {
namespace {

// Thrown through MuJoCo's C frames: the library is built with unwind tables, and every caller of
// the engine treats an MjError as "this world's state is lost" and resets it.
void throw_mujoco_error(const char* msg) { throw MjError(std::string("MuJoCo error: ") + msg); }

void log_mujoco_warning(const char* msg) { std::fprintf(stderr, "[mujoco] warning: %s\n", msg); }

}  // namespace

void install_mujoco_handlers() {
  static std::once_flag once;
  std::call_once(once, [] {
    mju_user_error = throw_mujoco_error;
    mju_user_warning = log_mujoco_warning;
  });
}

MjWorld::MjWorld(const std::string& mjcf) {
  install_mujoco_handlers();
  // mjVFS is a few megabytes of fixed arrays: keep it off the stack.
  auto vfs = std::make_unique<mjVFS>();
  mj_defaultVFS(vfs.get());
  const char* kFile = "model.xml";
  if (mj_makeEmptyFileVFS(vfs.get(), kFile, static_cast<int>(mjcf.size())) != 0)
    throw MjError("MjWorld: could not create the in-memory MJCF file");
  std::memcpy(vfs->filedata[mj_findFileVFS(vfs.get(), kFile)], mjcf.data(), mjcf.size());
  char err[1024] = {0};
  m_ = mj_loadXML(kFile, vfs.get(), err, sizeof(err));
  mj_deleteVFS(vfs.get());
  if (!m_) throw MjError(std::string("MJCF did not compile: ") + (err[0] ? err : "unknown error"));
  d_ = mj_makeData(m_);
  if (!d_) {
    mj_deleteModel(m_);
    m_ = nullptr;
    throw MjError("MjWorld: mj_makeData failed");
  }
}

MjWorld::~MjWorld() { release(); }

MjWorld::MjWorld(MjWorld&& other) noexcept : m_(other.m_), d_(other.d_) {
  other.m_ = nullptr;
  other.d_ = nullptr;
}

MjWorld& MjWorld::operator=(MjWorld&& other) noexcept {
  if (this != &other) {
    release();
    m_ = other.m_;
    d_ = other.d_;
    other.m_ = nullptr;
    other.d_ = nullptr;
  }
  return *this;
}

void MjWorld::release() noexcept {
  if (d_) mj_deleteData(d_);
  if (m_) mj_deleteModel(m_);
  d_ = nullptr;
  m_ = nullptr;
}

bool MjWorld::unstable() const {
  // Full contact or constraint buffers drop constraints silently: objects may pass through each
  // other, so those count as well (the Python references raise on every MuJoCo warning).
  for (int w : {mjWARN_BADQPOS, mjWARN_BADQVEL, mjWARN_BADQACC, mjWARN_CONTACTFULL, mjWARN_CNSTRFULL})
    if (d_->warning[w].number > 0) return true;
  for (int i = 0; i < m_->nq; ++i)
    if (!std::isfinite(d_->qpos[i])) return true;
  for (int i = 0; i < m_->nv; ++i)
    if (!std::isfinite(d_->qvel[i])) return true;
  return false;
}

int MjWorld::id(int obj_type, const std::string& name) const {
  const int i = mj_name2id(m_, obj_type, name.c_str());
  if (i < 0)
    throw MjError("MjWorld: the model has no " + std::string(mju_type2Str(obj_type)) + " named '" + name + "'");
  return i;
}

SensorSlot MjWorld::sensor(const std::string& name) const {
  const int i = id(mjOBJ_SENSOR, name);
  return {m_->sensor_adr[i], m_->sensor_dim[i]};
}

}  // namespace ss
