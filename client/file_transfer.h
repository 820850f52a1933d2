// Files streamed to and from the server in chunks (store backups, class files): the
// client's half of Models.BackupStore / RestoreStore / ExportClass / ImportClass.
#pragma once

#include <grpcpp/grpcpp.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>

#include "silhouette/v1/silhouette.grpc.pb.h"

namespace silhouette {

// Writes the chunks `reader` yields into the new file `path`, through `path`.partial
// renamed at the end, so a failed or empty download leaves no file. Returns the
// stream's status (INVALID_ARGUMENT when `path` exists; INTERNAL for an empty stream);
// `bytes` gets the size written.
inline grpc::Status DownloadFile(const std::string& path,
                                 std::unique_ptr<grpc::ClientReader<v1::StoreFileChunk>> reader,
                                 int64_t* bytes) {
  *bytes = 0;
  const std::string partial = path + ".partial";
  std::ofstream out(partial, std::ios::binary | std::ios::trunc);
  if (!out) return grpc::Status(grpc::StatusCode::INVALID_ARGUMENT, partial + ": cannot write");
  v1::StoreFileChunk chunk;
  while (reader->Read(&chunk)) {
    out.write(chunk.data().data(), static_cast<std::streamsize>(chunk.data().size()));
    *bytes += static_cast<int64_t>(chunk.data().size());
  }
  grpc::Status status = reader->Finish();
  out.close();
  if (status.ok() && (!out.good() || *bytes == 0)) {
    status = grpc::Status(grpc::StatusCode::INTERNAL, path + ": nothing written");
  }
  std::error_code ec;
  if (!status.ok()) {
    std::filesystem::remove(partial, ec);
    return status;
  }
  std::filesystem::rename(partial, path, ec);
  if (ec) return grpc::Status(grpc::StatusCode::INTERNAL, path + ": " + ec.message());
  return status;
}

// Sends the file at `path` in 1 MiB chunks; the first chunk carries `first`'s other
// fields. Returns the call's status.
template <typename Chunk, typename Writer>
grpc::Status UploadFile(const std::string& path, Chunk first, Writer* writer) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return grpc::Status(grpc::StatusCode::INVALID_ARGUMENT, path + ": cannot read");
  std::string buffer(1 << 20, '\0');
  Chunk chunk = std::move(first);
  while (in) {
    in.read(buffer.data(), static_cast<std::streamsize>(buffer.size()));
    if (in.gcount() <= 0) break;
    chunk.set_data(buffer.data(), static_cast<size_t>(in.gcount()));
    if (!writer->Write(chunk)) break;  // the server ended the call; Finish says why
    chunk = Chunk();
  }
  writer->WritesDone();
  return writer->Finish();
}

}  // namespace silhouette
