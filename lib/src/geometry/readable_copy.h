#pragma once
// Valid files OpenMesh's readers misread are given to them as a temporary copy without what
// trips them:
// - PLY (ascii and binary): a face element with list properties besides vertex_indices (MeshLab
//   writes a per-face `texcoord` list) makes every face after the first fail, and a list on the
//   vertices (a custom property, as in OpenMesh's own cube-minimal-custom_props.ply) makes the
//   reader give up on the faces ("unsupported element vertex");
// - ascii OFF: `#` comments (allowed by the format anywhere) make the reader stop.
// Each function returns the copy's path, which the caller removes, or an empty string when the
// file can be read as it is.

#include <string>

namespace penumbra::geometry {

/// A temporary copy of the PLY file `path` without its vertex lists and its face lists other
/// than vertex_indices, which the caller removes; empty when the file has none (it is read as
/// it is). Throws InputError naming `path` when the body ends early.
std::string ply_without_data_lists(const std::string& path);

/// A temporary copy of the ascii OFF file `path` without comments; empty when it has none.
std::string off_without_comments(const std::string& path);

}  // namespace penumbra::geometry
