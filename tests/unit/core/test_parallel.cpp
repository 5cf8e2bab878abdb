// ThreadLimit: the one place a thread count is checked and applied to TBB.
#include <tbb/info.h>

#include <catch2/catch.hpp>

#include "sandref/core/parallel.h"
#include "support/errors.h"

using namespace sandref;
using sandref::test::errorOf;

TEST_CASE("ThreadLimit: applies a count while alive and reports it", "[core][threads]") {
    const int all = activeThreadCount();
    CHECK(all == tbb::info::default_concurrency());
    {
        const ThreadLimit one(1);
        CHECK(one.count() == 1);
        CHECK(activeThreadCount() == 1);
        {
            // Limits nest: the smallest alive applies.
            const ThreadLimit two(2);
            CHECK(two.count() == 1);
        }
        CHECK(activeThreadCount() == 1);
    }
    CHECK(activeThreadCount() == all);
    {
        const ThreadLimit two(2);
        CHECK(two.count() == 2); // the limit asked for, even above the core count
    }
    CHECK(activeThreadCount() == all);
}

TEST_CASE("ThreadLimit: 0 means all cores", "[core][threads]") {
    const int all = activeThreadCount();
    const ThreadLimit none(0);
    CHECK(none.count() == all);
}

TEST_CASE("ThreadLimit: counts outside [0, kMaxThreads] are input errors", "[core][threads]") {
    const int all = activeThreadCount();
    CHECK(errorOf([] { const ThreadLimit l(-3); }) ==
          "thread count -3 outside [0, 1024] (0 = all cores)");
    CHECK(errorOf([] { const ThreadLimit l(kMaxThreads + 1); }) ==
          "thread count 1025 outside [0, 1024] (0 = all cores)");
    CHECK(activeThreadCount() == all); // a refused count changes nothing
    CHECK(errorOf([] { const ThreadLimit l(kMaxThreads); }).empty());
}
