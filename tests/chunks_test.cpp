// The chunks a split render is cut into: every sample handed out exactly once, and the films
// summed in chunk order whatever order they arrive in.
#include "render/chunks.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <numeric>
#include <random>
#include <thread>

#include "core/error.h"

namespace swell {
namespace {

TEST(ChunkPlan, CoversTheRangeOnce) {
  ChunkPlan plan{100, 1050, 128};
  ASSERT_EQ(plan.chunks(), 8u);  // 950 samples: 7 of 128 and one of 54
  uint64_t next = 100;
  for (uint64_t i = 0; i < plan.chunks(); ++i) {
    SampleChunk c = plan.chunk(i);
    EXPECT_EQ(c.index, i);
    EXPECT_EQ(c.first, next);
    EXPECT_EQ(c.count, i + 1 < plan.chunks() ? 128u : 54u);
    next += c.count;
  }
  EXPECT_EQ(next, 1050u);
  EXPECT_EQ((ChunkPlan{5, 5, 10}.chunks()), 0u);
}

TEST(ChunkQueue, ThreadsTakeEveryChunkOnceAndGivenBackChunksComeFirst) {
  ChunkPlan plan{0, 100000, 37};
  ChunkQueue queue(plan);
  std::vector<std::vector<uint64_t>> taken(4);
  std::vector<std::thread> threads;
  for (auto& mine : taken) {
    threads.emplace_back([&queue, &mine] {
      while (auto c = queue.next()) mine.push_back(c->index);
    });
  }
  for (auto& t : threads) t.join();
  std::vector<uint64_t> all;
  for (auto& mine : taken) all.insert(all.end(), mine.begin(), mine.end());
  std::sort(all.begin(), all.end());
  std::vector<uint64_t> expected(plan.chunks());
  std::iota(expected.begin(), expected.end(), 0);
  EXPECT_EQ(all, expected);

  ChunkQueue again(plan);
  SampleChunk first = *again.next();
  again.next();
  again.give_back(first);
  EXPECT_EQ(again.next()->index, first.index);
  EXPECT_EQ(again.next()->index, 2u);
  again.stop();
  EXPECT_FALSE(again.next().has_value());
}

Film random_film(int w, int h, std::mt19937& rng) {
  Film f(w, h);
  std::uniform_real_distribution<float> u(0.0f, 1000.0f);
  for (float& s : f.sum) s = u(rng);
  for (uint32_t& c : f.count) c = rng() % 5;
  return f;
}

TEST(FilmAssembler, AnyArrivalOrderGivesTheSameSumsAsChunkOrder) {
  const ChunkPlan plan{0, 64 * 9, 64};
  std::mt19937 rng(7);
  std::vector<Film> films;
  for (uint64_t i = 0; i < plan.chunks(); ++i) films.push_back(random_film(4, 4, rng));

  FilmAssembler in_order(plan, Film(4, 4));
  for (uint64_t i = 0; i < plan.chunks(); ++i) in_order.add(plan.chunk(i), films[i]);
  ASSERT_TRUE(in_order.complete());

  // The reference: doubles summed in chunk order by hand.
  std::vector<double> expected(films[0].sum.size(), 0.0);
  for (const Film& f : films) {
    for (size_t i = 0; i < expected.size(); ++i) expected[i] += f.sum[i];
  }
  EXPECT_EQ(in_order.sums(), expected);

  std::vector<uint64_t> order(plan.chunks());
  std::iota(order.begin(), order.end(), 0);
  for (int trial = 0; trial < 5; ++trial) {
    std::shuffle(order.begin(), order.end(), rng);
    FilmAssembler shuffled(plan, Film(4, 4));
    for (uint64_t i : order) {
      EXPECT_FALSE(shuffled.complete());
      shuffled.add(plan.chunk(i), films[i]);
    }
    EXPECT_TRUE(shuffled.complete());
    EXPECT_EQ(shuffled.sums(), expected);
    EXPECT_EQ(shuffled.film().count, in_order.film().count);
  }
}

TEST(FilmAssembler, SamplesDoneIsThePrefixSummedSoFar) {
  const ChunkPlan plan{30, 330, 100};  // resumed after 30 samples: chunks of 100, 100, 100
  Film start(2, 2);
  start.count = {8, 8, 7, 7};
  FilmAssembler a(plan, start);
  Film chunk(2, 2);
  EXPECT_EQ(a.samples_done(), 30u);
  a.add(plan.chunk(1), chunk);  // early: waits for chunk 0
  EXPECT_EQ(a.samples_done(), 30u);
  a.add(plan.chunk(0), chunk);
  EXPECT_EQ(a.samples_done(), 230u);
  EXPECT_EQ(a.film().count, start.count);  // the chunk films added nothing but zeros
  EXPECT_EQ(a.wait_for_progress(30), 230u);
  a.add(plan.chunk(2), chunk);
  EXPECT_EQ(a.samples_done(), 330u);
  EXPECT_TRUE(a.complete());
}

TEST(FilmAssembler, RejectsWrongSizesAndRepeats) {
  const ChunkPlan plan{0, 300, 100};
  FilmAssembler a(plan, Film(3, 2));
  EXPECT_THROW(a.add(plan.chunk(0), Film(2, 3)), Error);
  a.add(plan.chunk(1), Film(3, 2));
  EXPECT_THROW(a.add(plan.chunk(1), Film(3, 2)), Error);
  a.add(plan.chunk(0), Film(3, 2));
  EXPECT_THROW(a.add(plan.chunk(0), Film(3, 2)), Error);
  EXPECT_THROW(a.add(SampleChunk{7, 700, 100}, Film(3, 2)), Error);
}

}  // namespace
}  // namespace swell
