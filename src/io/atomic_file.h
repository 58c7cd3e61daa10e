// Writing outputs so that they are never left half-written: the content
// goes to "<path>.tmp.<pid>" in the same directory, the stream is checked
// and flushed, then renamed over <path>. On any failure the temporary is
// removed and an InputError names the path. A <path> that is a symbolic
// link is written through: the temporary goes beside the link's final
// target and is renamed onto it, so the link stays a link.
#ifndef RADREG_IO_ATOMIC_FILE_H_
#define RADREG_IO_ATOMIC_FILE_H_

#include <functional>
#include <ostream>
#include <string>

namespace radreg {

void WriteFileAtomically(const std::string& path, const std::function<void(std::ostream&)>& write);

// `path` with every symbolic link in it followed (also a dangling last
// one, to where it points), made absolute and normal: the file a write to
// `path` lands in. Two paths name the same file when their ResolvedPath
// are equal (or, both existing, they are hard links: SameFile).
std::string ResolvedPath(const std::string& path);
bool SameFile(const std::string& a, const std::string& b);

// Creates a directory (and parents) if missing; InputError on failure.
void EnsureDirectory(const std::string& dir);

// The shortest decimal text that reads back as exactly the same double
// (std::to_chars), so written files round-trip bit for bit.
std::string FormatDouble(double value);

}  // namespace radreg

#endif  // RADREG_IO_ATOMIC_FILE_H_
