#pragma once
// The installation of a sonar on a vessel: what the .all 'I', KMALL #IIP and 7k 7030 records
// carry. Frame: vessel coordinate system (SCS) x forward, y starboard, z down, metres, re the
// vessel reference point. Angles in degrees: roll (about x), pitch (about y), heading (about z).

#include <cstdint>
#include <string>

namespace mbemu::model {

struct Offsets {
  double x_m = 0.0;  ///< forward
  double y_m = 0.0;  ///< starboard
  double z_m = 0.0;  ///< down
  double roll_deg = 0.0;
  double pitch_deg = 0.0;
  double heading_deg = 0.0;
  double latency_s = 0.0;  ///< sensor time delay (s), where meaningful
};

struct Installation {
  std::uint16_t model_number = 2040;  ///< echo sounder model (2040, 712, 304, 50 for a T50 ...)
  std::string model_name = "EM2040";  ///< e.g. "EM2040", "SeaBat T50"
  std::uint8_t system_id = 1;         ///< processing unit id (KMALL systemID)
  std::uint32_t serial_number = 100;  ///< head / system serial number
  std::uint32_t secondary_serial = 0;
  std::string software_version = "mbemu 0.1";
  Offsets tx;              ///< transmit array
  Offsets rx;              ///< receive array
  Offsets motion_sensor;   ///< attitude sensor (its mounting angles are its alignment)
  Offsets position_antenna;///< GNSS antenna (attitude angles unused)
  double waterline_z_m = 0.0;  ///< z of the waterline re the reference point (m, down; negative
                               ///< when the waterline is above the reference point)
  std::uint16_t survey_line = 0;
  std::string ship_name = "MBEMU";
};

}  // namespace mbemu::model
