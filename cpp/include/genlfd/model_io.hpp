#pragma once
/// @file model_io.hpp
/// The versioned JSON model file shared by C++ and Python (format described in
/// docs/model-format.md). Loading validates everything; saving is atomic.

#include <string>

#include "genlfd/tpgmm.hpp"

namespace genlfd {

constexpr const char* kModelFormatName = "genlfd-tpgmm";
constexpr int kModelFormatVersion = 1;

/// The model as JSON text. @throws NotFittedError for an unfitted model
std::string model_to_json(const TPGMM& model);
/// @param source names the origin (file path) in error messages
/// @throws ModelFormatError naming the key or value that is missing, malformed or inconsistent,
///         or a version newer than kModelFormatVersion
TPGMM model_from_json(const std::string& text, const std::string& source = "model");

/// Writes through write_file_atomically. @throws InvalidInput if the file cannot be written
void save_model(const TPGMM& model, const std::string& path);
/// @throws ModelFormatError if the file is missing, unreadable, truncated or invalid
TPGMM load_model(const std::string& path);

/// The bytes of a model file. Only a regular file is opened (a FIFO would block the reader).
/// @throws ModelFormatError if it is missing or unreadable; InvalidInput if it is a folder, a
///         FIFO or a device
std::string read_model_file(const std::string& path);

/// Writes `text` to a temporary file in the directory of `path`, then renames it over `path`, so
/// readers never see a half-written file (every genlfd model file is saved this way).
/// @throws InvalidInput naming `path` (message starts "save: ") if it cannot be written
void write_file_atomically(const std::string& path, const std::string& text);

}  // namespace genlfd
