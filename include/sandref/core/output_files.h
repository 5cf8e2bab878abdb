// Output files written all or nothing (docs/reliability.md).
//
// Every file a command writes is first written under a temporary name in its own folder; only
// when every one of them has been written completely (each write, flush and close checked) are
// they renamed over their targets, together. If anything fails — a write, a full disk, a rename,
// an exception, SIGINT/SIGTERM/SIGHUP — the temporaries are removed and every old file is left
// exactly as it was.
#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace sandref {

class OutputSet {
public:
    OutputSet();
    ~OutputSet(); // removes the temporaries of a set that was not committed
    OutputSet(const OutputSet&) = delete;
    OutputSet& operator=(const OutputSet&) = delete;

    // Reserves a temporary file next to `path` (same folder and extension, created empty and
    // exclusively, so no other process or earlier run owns it) and returns its name. Throws
    // InputError when the folder does not exist, `path` is a folder, or `path` is the same file
    // as an output already in the set; RenderError when no temporary can be created.
    std::string add(const std::string& path);

    // Renames every temporary over its target. When one rename fails, the targets already
    // replaced get their old contents back (kept through a hard link until the end), the
    // remaining temporaries are removed and RenderError names the file and the reason.
    void commit();

    // Removes every temporary now (also done by the destructor).
    void abandon() noexcept;

    [[nodiscard]] std::size_t size() const noexcept { return mEntries.size(); }

private:
    struct Entry {
        std::string target, temp;
        int slot = -1; // index in the signal-cleanup registry
    };
    std::vector<Entry> mEntries; // emptied by commit() and abandon()
};

// Checks, before any work is done, that `path` can become an output: its folder exists and is a
// folder, and `path` itself is not a folder. Throws InputError ("<path>: output folder '...' does
// not exist", "<path>: is a folder").
void checkOutputPath(const std::string& path);

// True when `a` and `b` name the same file (the same path after resolving the folder, or the
// same existing inode).
[[nodiscard]] bool sameOutputFile(const std::string& a, const std::string& b);

// Writes `bytes` to `path` (created or truncated), checking every write(2), fsync(2) and
// close(2); throws RenderError "<path>: cannot write <what>: <reason>". With `sync` false the
// fsync is left out: for bookkeeping that its reader validates and can make again (the suite's
// done-markers, case pages and reference records; docs/reliability.md, "Outputs: all or nothing").
void writeFileChecked(const std::string& path, std::string_view bytes, std::string_view what,
                      bool sync = true);

// Makes a failed write to a file beyond RLIMIT_FSIZE an error (EFBIG) instead of killing the
// process with SIGXFSZ. Called by OutputSet's constructor.
void ignoreFileSizeSignal() noexcept;

} // namespace sandref
