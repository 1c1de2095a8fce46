// The discrete-time Riccati numerics of riccati.hpp, compiled once for the firmware's sizes: the design model
// (5 states) and the estimator (6); zoh_discretise<N, 1> instantiates expm<N + 1>. The decompositions they
// share are riccati_decompositions.cpp's.
#include "riccati_impl.hpp"

namespace rispa::control {

template Solved<Eigen::Matrix<double, 5, 5>> solve_dare<5, 1>(const Eigen::Matrix<double, 5, 5>&,
                                                              const Eigen::Matrix<double, 5, 1>&,
                                                              const Eigen::Matrix<double, 5, 5>&,
                                                              const Eigen::Matrix<double, 1, 1>&);
template class DiscreteDre<5, 1>;
template void zoh_discretise<5, 1>(const Eigen::Matrix<double, 5, 5>&, const Eigen::Matrix<double, 5, 1>&,
                                   double, Eigen::Matrix<double, 5, 5>&, Eigen::Matrix<double, 5, 1>&);
template void zoh_discretise<6, 1>(const Eigen::Matrix<double, 6, 6>&, const Eigen::Matrix<double, 6, 1>&,
                                   double, Eigen::Matrix<double, 6, 6>&, Eigen::Matrix<double, 6, 1>&);

}  // namespace rispa::control
