#pragma once
// Pictures are drawn into memory and written with write_file (atomic): a failed or interrupted
// write never leaves a half picture under the final name.

#include <cairo.h>

#include <string>

namespace interplay::app {

/// A cairo write callback that appends to the std::string passed as closure.
inline cairo_status_t append_to_string(void* closure, const unsigned char* data, unsigned int length) {
  static_cast<std::string*>(closure)->append(reinterpret_cast<const char*>(data), length);
  return CAIRO_STATUS_SUCCESS;
}

}  // namespace interplay::app
