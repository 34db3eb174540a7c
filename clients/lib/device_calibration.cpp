#include "clients/lib/device_calibration.hpp"

#include <cmath>
#include <sstream>

#include "clients/lib/message_checks.hpp"
#include "clients/lib/profile.hpp"
#include "idl/wire/wire.hpp"

namespace colocate::client {
namespace {

using detail::DecodePose;
using detail::Finite;
using detail::FiniteVector3;

calib::PhantomModel DecodePhantom(const PhantomTableMsg& msg) {
  calib::PhantomModel model;
  for (int j = 0; j < calib::kDhhRowCount; ++j) {
    const auto& r = msg.rows()[static_cast<std::size_t>(j)];
    const std::string field = "phantom.rows[" + std::to_string(j) + "]";
    calib::DhhRow row;
    row.d_mm = Finite(r.d_mm(), field + ".d_mm");
    row.a_mm = Finite(r.a_mm(), field + ".a_mm");
    row.alpha_rad = Finite(r.alpha_rad(), field + ".alpha_rad");
    row.beta_rad = Finite(r.beta_rad(), field + ".beta_rad");
    row.gamma_rad = Finite(r.gamma_rad(), field + ".gamma_rad");
    calib::SetRow(model.table, j, row);
  }
  model.joint3 = msg.joint3_absolute() ? calib::Joint3Convention::kAbsolute
                                       : calib::Joint3Convention::kRelative;
  return model;
}

Eigen::Matrix<double, 6, 1> StdDev6(const std::array<double, 6>& v, const std::string& field) {
  Eigen::Matrix<double, 6, 1> out;
  for (int i = 0; i < 6; ++i) {
    out[i] = Finite(v[static_cast<std::size_t>(i)], field + "[" + std::to_string(i) + "]");
  }
  return out;
}

calib::CorrectionTable DecodeCorrection(const CorrectionTableMsg& msg, std::size_t max_nodes) {
  calib::GridGeometry grid;
  grid.origin_mm = FiniteVector3(msg.origin_mm(), "tracker_correction.origin_mm");
  grid.spacing_mm = Finite(msg.spacing_mm(), "tracker_correction.spacing_mm");
  if (grid.spacing_mm <= 0.0) {
    throw wire::WireError("tracker_correction.spacing_mm", "must be > 0");
  }
  std::size_t count = 1;
  for (int a = 0; a < 3; ++a) {
    const int d = msg.dims()[static_cast<std::size_t>(a)];
    if (d < 2) {
      throw wire::WireError("tracker_correction.dims[" + std::to_string(a) + "]",
                            "must be >= 2, got " + std::to_string(d));
    }
    grid.dims[static_cast<std::size_t>(a)] = d;
    count *= static_cast<std::size_t>(d);
    if (count > max_nodes) {
      throw wire::WireError("tracker_correction.dims",
                            "more than " + std::to_string(max_nodes) + " nodes");
    }
  }
  if (msg.nodes().size() != count) {
    throw wire::WireError("tracker_correction.nodes",
                          "holds " + std::to_string(msg.nodes().size()) + " nodes, dims give " +
                              std::to_string(count));
  }
  if (msg.regions().size() > 64) {
    throw wire::WireError("tracker_correction.regions", "more than 64 boxes");
  }
  std::vector<calib::Box3> regions;
  for (std::size_t i = 0; i < msg.regions().size(); ++i) {
    const std::string field = "tracker_correction.regions[" + std::to_string(i) + "]";
    calib::Box3 box;
    box.min_mm = FiniteVector3(msg.regions()[i].min_mm(), field + ".min_mm");
    box.max_mm = FiniteVector3(msg.regions()[i].max_mm(), field + ".max_mm");
    regions.push_back(box);
  }
  std::vector<calib::NodeCorrection> nodes(count);
  for (std::size_t i = 0; i < count; ++i) {
    const auto& n = msg.nodes()[i];
    // Naming every node's field costs a string per node; build it only on failure.
    auto& out = nodes[i];
    for (int a = 0; a < 3; ++a) {
      const auto k = static_cast<std::size_t>(a);
      out.dp_mm[a] = n.dp_mm()[k];
      out.rotation_vector_rad[a] = n.rotation_vector_rad()[k];
    }
    out.support = n.support();
    out.supported = n.supported();
    out.predicted_error_mm = n.predicted_error_mm();
    if (!out.dp_mm.allFinite() || !out.rotation_vector_rad.allFinite() ||
        !std::isfinite(out.support) || !std::isfinite(out.predicted_error_mm)) {
      throw wire::WireError("tracker_correction.nodes[" + std::to_string(i) + "]",
                            "holds a value that is not finite");
    }
  }
  // The trust figures, each checked by name: finite and >= 0, the exponent within [0, 8]. A
  // range model of scale 0 is none (a table without it predicts far_error_mm outside the grid).
  auto figure = [](double value, const char* field) {
    if (!std::isfinite(value) || value < 0.0) {
      throw wire::WireError(std::string("tracker_correction.") + field,
                            "must be finite and >= 0, got " + std::to_string(value));
    }
    return value;
  };
  calib::TableTrust trust;
  trust.continuous = msg.continuous();
  trust.margin_mm = figure(msg.margin_mm(), "margin_mm");
  trust.far_error_mm = figure(msg.far_error_mm(), "far_error_mm");
  trust.range_error.at_1m_mm = figure(msg.range_error_at_1m_mm(), "range_error_at_1m_mm");
  trust.range_error.exponent = figure(msg.range_error_exponent(), "range_error_exponent");
  if (trust.range_error.exponent > 8.0) {
    throw wire::WireError(
        "tracker_correction.range_error_exponent",
        "must be within [0, 8], got " + std::to_string(trust.range_error.exponent));
  }
  trust.range_floor_mm = figure(msg.range_error_floor_mm(), "range_error_floor_mm");
  try {
    return calib::CorrectionTable(grid, std::move(regions), std::move(nodes), trust);
  } catch (const std::invalid_argument& e) {
    throw wire::WireError("tracker_correction", e.what());
  }
}

ProjectorCalibration DecodeProjector(const ProjectorCorrectionMsg& msg) {
  ProjectorCalibration out;
  calib::ProjectorCorrection& c = out.correction;
  for (int i = 0; i < 9; ++i) {
    c.homography(i / 3, i % 3) = Finite(msg.homography()[static_cast<std::size_t>(i)],
                                        "projector.homography[" + std::to_string(i) + "]");
  }
  if (!(std::abs(c.homography.determinant()) > 1e-12)) {
    throw wire::WireError("projector.homography", "singular projective map");
  }
  const int degree = msg.polynomial_degree();
  if (degree < 0 || degree > 5) {
    throw wire::WireError("projector.polynomial_degree",
                          "expected 0..5, got " + std::to_string(degree));
  }
  c.polynomial_degree = degree;
  c.centre_mm = Eigen::Vector2d(Finite(msg.centre_mm()[0], "projector.centre_mm[0]"),
                                Finite(msg.centre_mm()[1], "projector.centre_mm[1]"));
  c.scale_mm = Finite(msg.scale_mm(), "projector.scale_mm");
  if (!(c.scale_mm > 0.0)) throw wire::WireError("projector.scale_mm", "must be > 0");
  const int terms = calib::ProjectorTermCount(degree);
  if (msg.coefficients().size() != static_cast<std::size_t>(2 * terms)) {
    throw wire::WireError("projector.coefficients",
                          std::to_string(msg.coefficients().size()) + " values for degree " +
                              std::to_string(degree) + ", expected " + std::to_string(2 * terms));
  }
  c.coefficients.resize(2, terms);
  for (int i = 0; i < 2 * terms; ++i) {
    c.coefficients(i / terms, i % terms) =
        Finite(msg.coefficients()[static_cast<std::size_t>(i)],
               "projector.coefficients[" + std::to_string(i) + "]");
  }
  out.rms_mm = Finite(msg.rms_mm(), "projector.rms_mm");
  out.result_id = msg.result_id();
  return out;
}

}  // namespace

DeviceCalibration DecodeDeviceState(const DeviceState& message, std::size_t max_correction_nodes) {
  wire::CheckName(message.workbench(), "workbench");
  DeviceCalibration out;
  out.workbench = message.workbench();
  if (message.phantom().present()) {
    out.phantom = DecodePhantom(message.phantom());
    out.phantom_result_id = message.phantom().result_id();
  }
  if (message.tracker_registration().present()) {
    const auto& r = message.tracker_registration();
    TrackerRegistration reg;
    reg.X_phantom_transmitter =
        DecodePose(r.X_phantom_transmitter(), "tracker_registration.X_phantom_transmitter");
    reg.X_stylus_receiver =
        DecodePose(r.X_stylus_receiver(), "tracker_registration.X_stylus_receiver");
    reg.std_dev_phantom_transmitter = StdDev6(r.std_dev_phantom_transmitter(),
                                              "tracker_registration.std_dev_phantom_transmitter");
    reg.std_dev_stylus_receiver =
        StdDev6(r.std_dev_stylus_receiver(), "tracker_registration.std_dev_stylus_receiver");
    reg.result_id = r.result_id();
    out.tracker_registration = reg;
  }
  if (message.tracker_correction().present()) {
    out.tracker_correction = DecodeCorrection(message.tracker_correction(), max_correction_nodes);
    out.tracker_correction_result_id = message.tracker_correction().result_id();
  }
  if (message.screen_registration().present()) {
    const auto& s = message.screen_registration();
    ScreenCalibration screen;
    screen.X_screen_phantom =
        DecodePose(s.X_screen_phantom(), "screen_registration.X_screen_phantom");
    screen.width_mm = Finite(s.width_mm(), "screen_registration.width_mm");
    screen.height_mm = Finite(s.height_mm(), "screen_registration.height_mm");
    if (screen.width_mm <= 0.0 || screen.height_mm <= 0.0) {
      throw wire::WireError("screen_registration", "width_mm and height_mm must be > 0");
    }
    screen.result_id = s.result_id();
    out.screen = screen;
  }
  if (message.projector().present()) out.projector = DecodeProjector(message.projector());
  out.revision = message.revision();
  out.updated_us = message.updated_us();
  return out;
}

std::string DeviceCalibration::ToString() const {
  std::ostringstream out;
  out << "device state of workbench '" << workbench << "', revision " << RevisionText(revision)
      << "\n";
  out << "  PHANToM table: "
      << (phantom ? "result " + std::to_string(phantom_result_id) : std::string("none")) << "\n";
  out << "  tracker registration: "
      << (tracker_registration ? "result " + std::to_string(tracker_registration->result_id)
                               : std::string("none"))
      << "\n";
  out << "  tracker correction table: ";
  if (tracker_correction) {
    const auto& g = tracker_correction->grid();
    out << g.dims[0] << " x " << g.dims[1] << " x " << g.dims[2] << " nodes at " << g.spacing_mm
        << " mm, "
        << (tracker_correction->trust().continuous
                ? "continuous, margin " + std::to_string(tracker_correction->trust().margin_mm) +
                      " mm"
                : std::to_string(tracker_correction->UsableCellCount()) + " usable cells")
        << ", result " << tracker_correction_result_id << "\n";
  } else {
    out << "none\n";
  }
  out << "  screen registration: ";
  if (screen) {
    out << screen->width_mm << " x " << screen->height_mm << " mm, result " << screen->result_id
        << "\n";
  } else {
    out << "none\n";
  }
  out << "  projector linearisation: ";
  if (projector) {
    out << "projective + degree " << projector->correction.polynomial_degree
        << " polynomial, leave-one-out " << projector->rms_mm << " mm, result "
        << projector->result_id << "\n";
  } else {
    out << "none\n";
  }
  return out.str();
}

}  // namespace colocate::client
