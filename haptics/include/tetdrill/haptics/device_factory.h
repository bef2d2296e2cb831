// SPDX-License-Identifier: AGPL-3.0-or-later
// One place that turns a device spec string ("virtual", "scripted:PATH.csv", "hid", "hid:VID:PID")
// into a Device, shared by `tetdrill simulate` and tetdrill-gui so both accept the same specs and
// report the same errors.
#pragma once
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "tetdrill/core/tet_mesh.h"
#include "tetdrill/haptics/device.h"
#include "tetdrill/haptics/hid.h"

namespace tetdrill::haptics {

/// Folder of the HID device profiles: `given` (must exist; InputError "profile folder: …"),
/// $TETDRILL_DEVICE_PROFILES, next to the installed program (../share/tetdrill/devices), or
/// defaultDeviceProfileFolder().
std::string profileFolder(const std::string& given);

/// Top centre of the mesh's bounding box, lifted by `liftMm` along +z: where a device starts.
Vec3 aboveMesh(const core::TetMesh& mesh, double liftMm);

/// Builds the device named by `spec`: "virtual" (a VirtualDevice resting 2 radii above the mesh,
/// not spinning), "scripted:PATH.csv" (ScriptedDevice), "hid" (the first connected device that
/// matches a profile) or "hid:VID:PID" (only that one; it needs a profile). `profiles` is the
/// profile folder ("" searches as profileFolder() does). Throws InputError on bad input, worded
/// for any caller: "device spec: …" (or "profile folder: …", or the CSV file and line); the CLI
/// rewrites those parameter names into its options (app/cli/cli_support.h).
std::unique_ptr<Device> makeDevice(const std::string& spec, const std::string& profiles,
                                   const core::TetMesh& mesh, double burrRadiusMm,
                                   double forceLimitN);

/// HID interfaces connected now that match a profile of `profiles` (and `vidPid` when given),
/// each with its profile's name in `product` when hidapi gave none. Enumeration only; opens
/// nothing. Throws InputError for a bad profile folder, ProcessingError when hidapi fails.
std::vector<HidDeviceInfo> connectedHidDevices(
    const std::string& profiles,
    std::optional<std::pair<std::uint16_t, std::uint16_t>> vidPid = std::nullopt);

}  // namespace tetdrill::haptics
