// Sharing the cores of one machine between the meshlm runs on it. OpenMP
// threads that spin while waiting slow a second run on the same cores about
// tenfold (measured: 0.41 s/step alone, 20 s/step with two runs of two
// threads on two cores). Each run that picks its own thread count registers
// here and takes cores / (registered runs), re-read between steps, so that
// two runs each get half the machine and a run alone gets all of it.
// No torch: the caller applies the count.
#pragma once

#include <string>

namespace meshlm {

class MachineShare {
 public:
  // Registers this run as a file named by its pid in `dir` (default: $MESHLM_SHARE_DIR, else
  // /dev/shm/meshlm-runs, else the temp folder); never throws: without a
  // usable folder, threads() is simply all cores.
  explicit MachineShare(int cores, const std::string& dir = "");
  ~MachineShare();
  MachineShare(const MachineShare&) = delete;
  MachineShare& operator=(const MachineShare&) = delete;

  // max(1, cores / live registered runs); registrations of processes that
  // ended (killed without cleanup) are removed on the way.
  int threads() const;

 private:
  int cores_;
  std::string dir_, mine_;
};

}  // namespace meshlm
