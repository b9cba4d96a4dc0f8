#pragma once
// Kongsberg text samples shared by the K-Controller and control-plane tests (tests only).

#include <string>

namespace mbemu::test {

/// Sound Speed Manager's S01 layout (a Kongsberg profile sentence: 0, 5, 50 and 12000 m, with
/// temperatures); checksum 0x3d computed with Python.
inline const std::string kSsmS01 =
    "$MVS01,00000,0004,093000,17,12,2026,0.00,1512.3,10.50,34.00,\r\n"
    "5.00,1510.0,10.00,34.10,\r\n50.00,1490.5,6.00,34.50,\r\n12000.00,1675.8,0.00,0.00,\r\n"
    "6518.39,N,16823.25,W,0.0,,Source: hyo2.soundspeed,*3d\\\r\n";

}  // namespace mbemu::test
