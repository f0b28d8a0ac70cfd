"""Arrays in and out: what is read in place, what is copied (counted by the module's test hooks: the data
pointer the library was handed, the number of conversions), and results that own their memory."""

import gc

import numpy as np
import pytest

import dynkern
from dynkern._dynkern import _testing


@pytest.fixture(scope="module")
def fitted(data3):
    train, test = data3
    return dynkern.KernelRidge(kernel="rbfs", sigma=4.0, lam=1e-3, cv=0).fit(train.X, train.tau), test


def address(a):
    return a.__array_interface__["data"][0]


def test_fortran_float64_is_read_in_place_by_predict(fitted):
    est, test = fitted
    X = np.asfortranarray(test.X)
    _testing.reset()
    est.model_.predict(X)
    assert _testing.last_core_input() == address(X) and _testing.conversions() == 0
    _testing.reset()
    est.predict(X)  # through scikit-learn's validation too
    assert _testing.last_core_input() == address(X) and _testing.conversions() == 0


def test_fortran_float64_is_read_in_place_by_gram(fitted):
    _, test = fitted
    X = np.asfortranarray(test.X)
    Y = np.asfortranarray(test.X[:10])
    _testing.reset()
    dynkern.gram("rbfs", X)
    assert _testing.last_core_input() == address(X) and _testing.conversions() == 0
    dynkern.gram("rbfs", X, Y)
    assert _testing.last_core_input() == address(Y) and _testing.conversions() == 0


def test_column_blocks_of_a_fortran_array_are_read_in_place(fitted):
    est, test = fitted
    wide = np.asfortranarray(np.hstack([test.X, test.X]))
    block = wide[5:, :9]  # a view: unit row stride, column stride = the parent's rows
    _testing.reset()
    predicted = est.model_.predict(block)
    assert _testing.last_core_input() == address(block) and _testing.conversions() == 0
    np.testing.assert_array_equal(predicted, est.model_.predict(np.array(test.X[5:], order="F")))


def test_c_order_float64_is_read_in_place_by_predict(fitted, data3):
    est, test = fitted
    train, _ = data3
    scaled = dynkern.KernelRidge(kernel="rbf", sigma=4.0, lam=1e-3, cv=0, scale_inputs=True,
                                 standardize_targets=True).fit(train.X, train.tau)
    wide = np.ascontiguousarray(np.hstack([test.X, test.X]))
    for model in (est, scaled):
        expected = model.predict(np.asfortranarray(test.X))
        for X in (np.ascontiguousarray(test.X), wide[3:, 9:]):  # C order; a column block of a C array (row stride 18)
            _testing.reset()
            predicted = model.model_.predict(X)
            assert _testing.last_core_input() == address(X) and _testing.conversions() == 0
            _testing.reset()
            assert_same = model.predict(X)  # through scikit-learn's validation too
            assert _testing.last_core_input() == address(X) and _testing.conversions() == 0
            np.testing.assert_array_equal(predicted, expected[len(expected) - len(X):])  # bit for bit, as Fortran order
            np.testing.assert_array_equal(assert_same, predicted)


def test_float32_is_converted_once(fitted):
    est, test = fitted
    for X in (np.asfortranarray(test.X, dtype=np.float32), np.ascontiguousarray(test.X, dtype=np.float32)):
        _testing.reset()
        predicted = est.predict(X)
        assert _testing.conversions() == 1
        # float32 values widened exactly: the same as predicting their float64 copy
        np.testing.assert_array_equal(predicted, est.predict(np.asfortranarray(X, dtype=np.float64)))


def test_other_dtypes_are_converted_once(fitted):
    est, test = fitted
    expected = est.predict(test.X)
    for X in (test.X.astype(">f8"), test.X.astype(np.longdouble)):  # big-endian; wider than float64
        _testing.reset()
        np.testing.assert_array_equal(est.model_.predict(X), expected)
        assert _testing.conversions() == 1
    ints = np.round(test.X * 1000).astype(np.int32)
    np.testing.assert_array_equal(est.model_.predict(ints), est.model_.predict(ints.astype(np.float64)))


def test_fit_copies_each_array_once(data3):
    train, _ = data3
    for X, Y in ((np.asfortranarray(train.X), np.asfortranarray(train.tau)),
                 (np.ascontiguousarray(train.X), np.ascontiguousarray(train.tau)),
                 (train.X.astype(np.float32), train.tau.astype(np.float32))):
        _testing.reset()
        dynkern.KernelRidge(kernel="rbf", sigma=4.0, lam=1e-3, cv=0).fit(X, Y)
        assert _testing.conversions() == 2  # X and Y into the library's data set, nothing else


def test_strided_and_reversed_inputs_give_the_same_predictions(fitted):
    est, test = fitted
    expected = est.predict(test.X)
    np.testing.assert_array_equal(est.predict(np.ascontiguousarray(test.X)[::-1])[::-1], expected)
    doubled = np.repeat(test.X, 2, axis=0)
    np.testing.assert_array_equal(est.predict(doubled[::2]), expected)
    np.testing.assert_array_equal(est.predict(test.X.tolist()), expected)
    np.testing.assert_array_equal(est.predict(test.X.astype(object)), expected)


def test_results_own_their_memory(data3):
    train, test = data3
    est = dynkern.KernelRidge(kernel="rbf", sigma=4.0, lam=1e-3, cv=0).fit(train.X, train.tau)
    predicted = est.predict(test.X)
    expected = predicted.copy()
    del est  # the model and everything the library allocated for it go
    gc.collect()
    scratch = [np.full(4096, 7.0) for _ in range(64)]  # reuse freed memory, if any were still referenced
    assert predicted.flags.writeable and predicted.dtype == np.float64 and predicted.flags.f_contiguous
    assert predicted.base is not None  # the library's buffer, owned by the array and freed with it
    np.testing.assert_array_equal(predicted, expected)
    predicted += scratch[0][: predicted.shape[1]]
