// Material parameters (per material) and the effective parameters of a material pair. Kept apart from the
// per-contact history (contact_history.hpp), as MercuryDPM separates species from interactions.
#pragma once
#include <string>
#include <vector>

namespace dpiflow::dem {

struct Material {
  std::string name;
  double density = 1000;      // kg/m^3 (unused for walls)
  double youngs = 1e8;        // E, Pa
  double poisson = 0.3;       // nu
  double hamaker = 0;         // H, J
  double friction = 0.3;      // mu_s, sliding friction coefficient
  double rolling = 0.01;      // mu_r', rolling friction as a fraction of R* (the Yu form mu_r = mu_r' R*)
  double damping_n = 0.3;     // c_n of the nonlinear viscous normal damping (Yu form)
  double damping_t = 0.3;     // c_t, tangential
  double surface_energy = 0;  // gamma, J/m^2 (JKR: work of adhesion w = 2 sqrt(gamma_i gamma_j))
  double shear_modulus() const { return youngs / (2 * (1 + poisson)); }
};

// Effective values of a pair (i, j); for a wall the wall's material is j with 1/R_j = 1/m_j = 0.
struct PairParams {
  double e_star = 0;  // 1/E* = (1-nu_i^2)/E_i + (1-nu_j^2)/E_j
  double g_star = 0;  // 1/G* = (2-nu_i)/G_i + (2-nu_j)/G_j
  double mu_s = 0, mu_r = 0, c_n = 0, c_t = 0;
  double hamaker = 0;  // H_ij = sqrt(H_i H_j)
  double work = 0;     // JKR work of adhesion w = 2 sqrt(gamma_i gamma_j)
  double jkr_c = 0;    // sqrt(2 pi w / E*), m^(1/2)   (derived from work and e_star by finalize())
  double jkr_k = 0;    // sqrt(8 pi w E*): the adhesive term of the JKR force is jkr_k a^(3/2) (derived)
};

// Pair table over materials: combining rules above; mu_s, mu_r', c_n, c_t are the mean of the two materials
// [choice] unless set explicitly with set_pair().
class MaterialTable {
 public:
  int add(const Material& m);  // returns the id
  const Material& operator[](int id) const { return materials_[static_cast<std::size_t>(id)]; }
  int size() const { return static_cast<int>(materials_.size()); }
  int find(const std::string& name) const;  // -1 if absent
  void finalize();                          // computes the pair table (call after the last add / set_pair)
  void set_pair(int a, int b, const PairParams& p);
  const PairParams& pair(int a, int b) const { return pairs_[static_cast<std::size_t>(a * n_ + b)]; }
  static PairParams combine(const Material& a, const Material& b);
  static void derive(PairParams& p);  // the derived fields (jkr_c, jkr_k) from work and e_star

 private:
  std::vector<Material> materials_;
  std::vector<PairParams> pairs_;
  std::vector<std::pair<std::pair<int, int>, PairParams>> overrides_;
  int n_ = 0;  // size() when the pair table was computed
};

}  // namespace dpiflow::dem
