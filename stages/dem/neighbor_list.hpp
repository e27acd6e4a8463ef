// Verlet list of the small particles, built on a hashed cell grid sized for them (the big bodies are handled
// apart by the system: each small particle is tested directly against each large body). The displacement
// criterion is measured relative to the mean displacement of the listed particles, so a uniformly drifting
// agglomerate never triggers a rebuild: pair distances do not change under a common translation. A rebuild
// is due when the two largest displacements (relative to that mean) sum to the skin.
// Per-pair contact history is carried across rebuilds.
#pragma once
#include <cstddef>
#include <cstdint>
#include <vector>

#include "stages/dem/effects/contact_state.hpp"
#include "stages/dem/particles.hpp"

namespace dpiflow::dem {

class NeighborList {
 public:
  // range: how far beyond touching a pair still interacts (vdW cut-off, JKR separation); skin: Verlet skin.
  void configure(double range, double skin) {
    range_ = range;
    skin_ = skin;
  }
  void build(const Particles& p, const std::vector<int>& members);
  bool needs_rebuild(const Particles& p);  // also updates the reference displacement
  double skin() const { return skin_; }
  // whether build() may test candidates eight at a time with AVX-512 (the same list; System::init sets it
  // where the CPU has AVX-512 F and VL and the lanes are on)
  void set_wide(bool on) { wide_ = on; }
  struct Candidates {             // the members of a cell's 27 neighbour cells (SoA), for build()
    const double *x, *y, *z, *r;  // position, radius + range + skin
    const int* id;
    std::size_t n;
  };
  long builds() const { return builds_; }

  // pairs (i < j) sorted by (i, j), with their history and (r_i + r_j + range)^2, the squared centre
  // distance within which the pair interacts (radii and range are fixed between builds)
  std::vector<int> pi, pj;
  std::vector<ContactHistory> hist;
  std::vector<double> cut2;
  // 1 where the pair was in range at the force loop's last pass (after a rebuild: where it carried a live
  // history). Only such a pair can hold a live history, so the force loop reads no other out-of-range
  // pair's history (the force loop keeps it up to date; build() sets it)
  std::vector<std::uint8_t> was_near;
  // the contact log's fields of each pair, carried over with hist; empty unless set_log(true)
  std::vector<ContactLogState> log;
  void set_log(bool on) { log_on_ = on; }

 private:
  double range_ = 0, skin_ = 0;
  bool log_on_ = false;
  long builds_ = 0;
  std::vector<int> members_;
  std::vector<Vec3> x_ref_;
  Vec3 mean_ = Vec3::Zero();  // mean displacement at the last check
  // scratch
  bool wide_ = false;
  // the members in bucket order (SoA), a cell's candidates, the neighbours found per member
  std::vector<double> sx_, sy_, sz_, sr_, cx_c_, cy_c_, cz_c_, cr_c_;
  std::vector<int> sid_, sk_, cid_c_;
  std::vector<std::size_t> seg_begin_, seg_len_;
  std::vector<int> cell_start_, fill_, bucket_of_, stamp_, found_;
  std::vector<long long> cx_, cy_, cz_;
  std::vector<int> npi_, npj_;
  std::vector<ContactHistory> nhist_;
  std::vector<ContactLogState> nlog_;
  std::vector<double> cut2_;
  std::vector<std::uint8_t> was_near_;
};

}  // namespace dpiflow::dem
