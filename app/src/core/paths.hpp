#pragma once
// Where the binary finds the data it ships with (models/, scenarios/, configs/), so it works from
// any folder and when installed or moved.

#include <filesystem>
#include <string>

namespace interplay::app {

/// A shipped file by its path relative to the data folder ("models/interplay.ipred"): the working
/// directory's copy when there is one, else $INTERPLAY_DATA/<relative>, else
/// <folder of the binary>/../share/interplay/<relative> (an install; the build tree has the same
/// layout, linked to the sources). When none exists, the relative path itself (so errors name it).
std::filesystem::path data_file(const std::string& relative);

/// The folder data_file() found, or "" (for `interplay config --paths` and errors).
std::string data_folder_description();

}  // namespace interplay::app
