// libFuzzer harness: the gains CSV reader (ParseCsv, strict numbers, the
// header checks). Any bytes: gains or std::invalid_argument.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <fstream>
#include <stdexcept>
#include <string>

#include "sera/toolbox/io/csv_table.h"
#include "sera/toolbox/io/gains_csv.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const sera::toolbox::CsvData csv = sera::toolbox::ParseCsv(text, "fuzz.csv");
    for (const auto& row : csv.rows) {
      if (row.size() != csv.header.size()) __builtin_trap();  // the contract ParseCsv states
      for (const auto& cell : row) (void)sera::toolbox::ParseCsvNumber(cell);
    }
  } catch (const std::invalid_argument&) {
  }
  // The file path of the reader, with the first byte choosing the row.
  // In memory (tmpfs) where there is one: a disk write per input made the
  // harness ten times slower.
  static const std::string path = std::string(access("/dev/shm", W_OK) == 0 ? "/dev/shm" : "/tmp") +
                                  "/sera_gains_fuzz_" + std::to_string(getpid()) + ".csv";
  std::ofstream(path, std::ios::binary).write(text.data(), static_cast<std::streamsize>(text.size()));
  try {
    (void)sera::toolbox::ReadGainsCsv(path, size ? data[0] % 4 : 0, 3);
  } catch (const std::invalid_argument&) {
  }
  return 0;
}
