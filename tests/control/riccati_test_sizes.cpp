// The sizes of riccati.hpp's templates that only the tests use (the 4-state HCS problem without the pressure
// lag, and 2x2 cases), compiled here rather than in the firmware's library (riccati.cpp has the firmware's
// sizes).
#include "riccati_impl.hpp"

namespace rispa::control {

template Eigen::Matrix2d expm<2>(const Eigen::Matrix2d&);
template Solved<Eigen::Matrix4d> solve_stein<4>(const Eigen::Matrix4d&, const Eigen::Matrix4d&);
template Solved<Eigen::Matrix4d> solve_dare<4, 1>(const Eigen::Matrix4d&, const Eigen::Vector4d&,
                                                  const Eigen::Matrix4d&, const Eigen::Matrix<double, 1, 1>&);
template void zoh_discretise<4, 1>(const Eigen::Matrix4d&, const Eigen::Vector4d&, double, Eigen::Matrix4d&,
                                   Eigen::Vector4d&);

}  // namespace rispa::control
