// Where operations live (by id) and for how long. A small interface so a later step can
// persist them. Implementations are thread-safe.
#ifndef PKBARRIER_SERVER_OPERATION_STORE_H_
#define PKBARRIER_SERVER_OPERATION_STORE_H_

#include <cstddef>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <unordered_map>
#include <vector>

#include "operation.h"

namespace pkbarrier::server {

class OperationStore {
 public:
  virtual ~OperationStore() = default;
  virtual void Put(std::shared_ptr<Operation> op) = 0;
  virtual std::shared_ptr<Operation> Get(const std::string& id) const = 0;
  virtual void Erase(const std::string& id) = 0;
  // Operations in creation order with sequence > `after`, at most `limit`.
  virtual std::vector<std::shared_ptr<Operation>> List(std::uint64_t after, std::size_t limit) const = 0;
  // Removes operations done for longer than `ttl`; returns how many.
  virtual std::size_t Expire(Clock::duration ttl) = 0;
  virtual std::size_t Size() const = 0;
};

class InMemoryOperationStore : public OperationStore {
 public:
  void Put(std::shared_ptr<Operation> op) override;
  std::shared_ptr<Operation> Get(const std::string& id) const override;
  void Erase(const std::string& id) override;
  std::vector<std::shared_ptr<Operation>> List(std::uint64_t after, std::size_t limit) const override;
  std::size_t Expire(Clock::duration ttl) override;
  std::size_t Size() const override;

 private:
  mutable std::mutex mu_;
  std::unordered_map<std::string, std::shared_ptr<Operation>> by_id_;
  std::map<std::uint64_t, std::shared_ptr<Operation>> by_sequence_;
};

}  // namespace pkbarrier::server

#endif  // PKBARRIER_SERVER_OPERATION_STORE_H_
