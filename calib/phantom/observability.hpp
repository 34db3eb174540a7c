#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

namespace colocate::calib {

// Options for AnalyzeObservability.
struct ObservabilityOptions {
  // A singular value below this fraction of the largest marks an unidentifiable parameter or
  // combination (numerically a null direction of the scaled Jacobian). Default 1e-6; values
  // below 1e-7 are not meaningful (singular values are resolved to about 1e-8 of the largest).
  double unidentifiable_ratio = 1e-6;
  // Components of a null direction at least this large (in the scaled, unit-norm singular
  // vector) are named in the report. Default 0.2.
  double report_component = 0.2;

  // False with *error naming the field for a ratio outside [1e-12, 1] or a component outside
  // [0, 1].
  bool IsValid(std::string* error) const;
};

// A null or near-null direction of the scaled Jacobian: the parameters that move together
// without changing any residual.
struct UnidentifiableCombination {
  double relative_singular_value = 0.0;  // sigma_i / sigma_max
  std::vector<std::string> names;        // the parameters involved, largest component first
  std::vector<double> components;        // their components in the scaled singular vector
  int dominant_column = -1;              // column with the largest component
  // "gamma6 (+0.71) gamma7 (-0.71), relative singular value 3e-17"
  std::string ToString() const;
};

// Observability of a least-squares problem from its aggregate Jacobian.
//
// Scaling: each column of J is divided by its Euclidean norm (Jacobi, unit column norm), so the
// condition number does not depend on the units of the parameters (mm against rad). A zero column
// (a parameter no residual depends on) is reported as unidentifiable.
struct ObservabilityReport {
  std::vector<std::string> column_names;
  std::vector<double> singular_values;  // of the scaled Jacobian, descending
  double condition_number = 0.0;        // sigma_max / sigma_min of the scaled Jacobian
  std::vector<UnidentifiableCombination> unidentifiable;
  // The direction of the smallest singular value, always filled when there are columns: what a
  // large condition number is made of.
  UnidentifiableCombination weakest;
  static constexpr const char* kScaling = "unit column norm (Jacobi)";
};

// Analyses J (rows: residuals, columns: parameters named by `column_names`).
// Throws std::invalid_argument when sizes disagree or J has fewer rows than columns.
ObservabilityReport AnalyzeObservability(const Eigen::MatrixXd& jacobian,
                                         const std::vector<std::string>& column_names,
                                         const ObservabilityOptions& options = {});

}  // namespace colocate::calib
