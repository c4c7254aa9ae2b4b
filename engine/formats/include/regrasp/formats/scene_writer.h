// Writing planner::Scene back as a scene file (docs/formats.md §1, `format: regrasp.scene/1`): the
// inverse of formats/scene_file.h, used by `regrasp gen-scenes` and `regrasp atlas`.
//
// The document is complete: every hand, object, grasp and planner value is written explicitly,
// nothing is left to the reader's defaults, so a scene file stays the same problem when the
// defaults change. Layout (keys in the order of docs/formats.md §1, two-space indentation, polygons
// as flow lists on one line):
//
//   format: regrasp.scene/1
//   name: <name>
//   description: "<text>"
//   gravity: [gx, gy]
//   hand: {palm: {pose, polygon}, fingers: [{name, base, limits_deg, links: [...]}, ...]}
//   object: {polygon: [[x, y], ...]}           (always the vertex list, never `regular`)
//   start: {palm_edge: i, x: x}
//   goal: {palm_edge: j, x: x}
//   planner: {method, spokes, contact_epsilon, step_deg, min_step_deg, max_nodes, time_limit_s,
//             joint_speed_deg_s}                (method: `thesis` or `default`)
//
// Numbers: lengths, coordinates and seconds are the shortest decimal text that reads back to the
// identical double (std::to_chars; exponents as `1e6`, `5e-5`). Angles are written in degrees,
// as the file format requires, choosing the shortest decimal d for which the reader's
// geometry::DegToRad(d) is the identical radian double. Such a d exists for every angle that was
// itself made by DegToRad from a double — every scene read from a file, the thesis hand, the
// planner defaults and every generated scene — and for about three radian doubles in four
// otherwise. (A degree double is 32 or 64 radian doubles wide; where it is 64, consecutive
// degrees land 1.1 radian doubles apart and the two roundings of d * kPi / 180 skip some more.)
// An angle without an exact degree text is written as the degree whose DegToRad is nearest:
// one double off, a relative error below 2.2e-16.
//
// What the format does not hold: links[0]'s own lower_rad/upper_rad/rest_rad (joint 0 uses the
// finger's limits and closes onto the object, so the reader gives links[0] its defaults: limits
// DegToRad(-180)..DegToRad(180), rest 0). Everything else in a Scene reads back equal, field by
// field, and writing the scene read back gives the same text again.
#pragma once

#include <filesystem>
#include <string>

#include "regrasp/planner/scene.h"

namespace regrasp::formats {

/// The scene as a complete `regrasp.scene/1` YAML document (layout above), ending in a newline.
/// The scene is written as it is; whether it is valid (convex polygons, reachable grasps, ranges)
/// is for formats::ParseScene to say when the text is read. Throws InputError only for what no
/// scene file can hold: a `name` or finger name that is not a plain name ([A-Za-z0-9._-]+, 1 to 100
/// characters, not "." or ".."), a description that is not valid UTF-8, a non-finite number or a
/// planner.method outside the enum (the message names the field, e.g. `hand.fingers[0].base`).
std::string SceneYaml(const planner::Scene& scene);

/// Writes SceneYaml(scene) to `path`. The text goes to a new temporary file in the same
/// directory (fsync'ed), which is then renamed onto `path`, so a reader never sees a half-written
/// file and a failed write leaves any previous file in place. The directory must exist.
/// Throws InputError (naming the path) when `path` exists and `overwrite` is false (checked
/// atomically: a file created meanwhile by someone else is not replaced either), when it is a
/// directory, a symbolic link ("is a symbolic link; refusing to write through it"; its
/// directory too, base/files.h), or when the file cannot be written ("<path>: cannot write:
/// <reason>"); and as SceneYaml.
void WriteSceneFile(const planner::Scene& scene, const std::filesystem::path& path,
                    bool overwrite = false);

}  // namespace regrasp::formats
