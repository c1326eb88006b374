// The batched engine's Pinocchio pass as one compiled loop (see ffsr_pin/model/pinocchio_pass.py).
//
// For K configurations q (K, nq) it calls, per row and in this order, what BatchModel._pinocchio_pass calls
// from Python: computeCentroidalMap (which also fills data.J and data.oMi), updateFramePlacement (only when
// positions are asked for) and getFrameJacobian(LOCAL_WORLD_ALIGNED) into a zeroed 6 x nv matrix; and copies
// data.Ag, the Jacobian and the frame's translation into the caller's row-major float64 arrays.
//
// Every Pinocchio call goes to the explicit instantiation in libpinocchio_default (the argument types are the
// context types Pinocchio instantiates: VectorXs, Matrix6xs), the same machine code the `pin` bindings run, so the
// numbers are bit-identical to the Python loop's. The Model and Data are the Python objects' own C++ objects,
// reached through boost.python's registry (the one of the wheel's libboost_python, which this module links).
//
// momentum_derivatives: for K states (q, v) it calls computeCentroidalDynamicsDerivatives with a = 0 per row, as
// the bindings do (into zeroed 6 x nv matrices), and copies ∂h/∂q (dh_dq), the manoeuvre's variational equation
// (ffsr_pin/model/momentum_derivatives.py).
#include <boost/python.hpp>

#include "pinocchio/algorithm/centroidal-derivatives.hpp"
#include "pinocchio/algorithm/centroidal.hpp"
#include "pinocchio/algorithm/frames.hpp"
#include "pinocchio/multibody.hpp"

#include <memory>
#include <string>

namespace bp = boost::python;
using Model = pinocchio::Model;
using Data = pinocchio::Data;

namespace
{
  [[noreturn]] void raise(PyObject * kind, const std::string & message)
  {
    PyErr_SetString(kind, message.c_str());
    bp::throw_error_already_set();
    throw 0; // not reached: throw_error_already_set throws
  }

  // A C-contiguous float64 buffer of the given shape, released on scope exit.
  class Array
  {
  public:
    Array(const bp::object & array, const char * name, bool writable, Py_ssize_t d0, Py_ssize_t d1, Py_ssize_t d2)
    {
      const int flags = PyBUF_C_CONTIGUOUS | PyBUF_FORMAT | (writable ? PyBUF_WRITABLE : 0);
      if (PyObject_GetBuffer(array.ptr(), &view_, flags) != 0)
      {
        PyErr_Clear();
        raise(PyExc_ValueError, std::string(name) + ": a C-contiguous float64 array of the pass's shape is needed");
      }
      const Py_ssize_t wanted[3] = {d0, d1, d2};
      const int ndim = d2 < 0 ? 2 : 3;
      bool ok = view_.format != nullptr && std::string(view_.format) == "d" && view_.ndim == ndim;
      for (int i = 0; ok && i < ndim; ++i)
        ok = view_.shape[i] == wanted[i];
      if (!ok)
      {
        PyBuffer_Release(&view_);
        raise(PyExc_ValueError, std::string(name) + ": a C-contiguous float64 array of the pass's shape is needed");
      }
    }
    ~Array()
    {
      PyBuffer_Release(&view_);
    }
    Array(const Array &) = delete;
    Array & operator=(const Array &) = delete;
    double * data() const
    {
      return static_cast<double *>(view_.buf);
    }

  private:
    Py_buffer view_;
  };

  template<typename T>
  T & extract_reference(const bp::object & object, const char * what)
  {
    bp::extract<T &> reference(object);
    if (!reference.check())
      raise(PyExc_TypeError, std::string("a pinocchio.") + what + " is needed");
    return reference();
  }

  using RowMajor6x = Eigen::Matrix<double, 6, Eigen::Dynamic, Eigen::RowMajor>;

  void pinocchio_pass(
    const bp::object & model_object,
    const bp::object & data_object,
    std::size_t frame_id,
    const bp::object & configurations,
    const bp::object & maps,
    const bp::object & jacobians,
    const bp::object & positions)
  {
    const Model & model = extract_reference<Model>(model_object, "Model");
    Data & data = extract_reference<Data>(data_object, "Data");
    if (frame_id >= static_cast<std::size_t>(model.nframes))
      raise(PyExc_ValueError, "frame_id is not a frame of the model");
    const Py_ssize_t K = PyObject_Length(configurations.ptr());
    if (K < 0)
      bp::throw_error_already_set();
    const Eigen::Index nq = model.nq, nv = model.nv;
    const Array Q(configurations, "configurations", false, K, nq, -1);
    const Array Ag(maps, "maps", true, K, 6, nv);
    const Array J(jacobians, "jacobians", true, K, 6, nv);
    const bool with_positions = !positions.is_none();
    double * ee = nullptr;
    std::unique_ptr<Array> P;
    if (with_positions)
    {
      P.reset(new Array(positions, "positions", true, K, 3, -1));
      ee = P->data();
    }
    pinocchio::context::VectorXs q(nq);
    pinocchio::context::Matrix6xs jacobian(6, nv);
    for (Py_ssize_t k = 0; k < K; ++k)
    {
      q = Eigen::Map<const pinocchio::context::VectorXs>(Q.data() + k * nq, nq);
      const pinocchio::context::Matrix6xs & Ag_k = pinocchio::computeCentroidalMap(model, data, q);
      Eigen::Map<RowMajor6x>(Ag.data() + k * 6 * nv, 6, nv) = Ag_k;
      if (with_positions)
        Eigen::Map<Eigen::Vector3d>(ee + 3 * k) =
          pinocchio::updateFramePlacement(model, data, frame_id).translation();
      jacobian.setZero();
      pinocchio::getFrameJacobian(model, data, frame_id, pinocchio::LOCAL_WORLD_ALIGNED, jacobian);
      Eigen::Map<RowMajor6x>(J.data() + k * 6 * nv, 6, nv) = jacobian;
    }
  }
  void momentum_derivatives(
    const bp::object & model_object,
    const bp::object & data_object,
    const bp::object & configurations,
    const bp::object & velocities,
    const bp::object & derivatives)
  {
    const Model & model = extract_reference<Model>(model_object, "Model");
    Data & data = extract_reference<Data>(data_object, "Data");
    const Py_ssize_t K = PyObject_Length(configurations.ptr());
    if (K < 0)
      bp::throw_error_already_set();
    const Eigen::Index nq = model.nq, nv = model.nv;
    const Array Q(configurations, "configurations", false, K, nq, -1);
    const Array V(velocities, "velocities", false, K, nv, -1);
    const Array D(derivatives, "derivatives", true, K, 6, nv);
    pinocchio::context::VectorXs q(nq), v(nv);
    const pinocchio::context::VectorXs a = pinocchio::context::VectorXs::Zero(nv);
    pinocchio::context::Matrix6xs dh_dq(6, nv), dhdot_dq(6, nv), dhdot_dv(6, nv), dhdot_da(6, nv);
    for (Py_ssize_t k = 0; k < K; ++k)
    {
      q = Eigen::Map<const pinocchio::context::VectorXs>(Q.data() + k * nq, nq);
      v = Eigen::Map<const pinocchio::context::VectorXs>(V.data() + k * nv, nv);
      dh_dq.setZero();
      dhdot_dq.setZero();
      dhdot_dv.setZero();
      dhdot_da.setZero();
      pinocchio::computeCentroidalDynamicsDerivatives(model, data, q, v, a, dh_dq, dhdot_dq, dhdot_dv, dhdot_da);
      Eigen::Map<RowMajor6x>(D.data() + k * 6 * nv, 6, nv) = dh_dq;
    }
  }

  // The model's sizes as this module reads them from the C++ object: Python compares them with the bindings'
  // before the first pass, so that a Model of another layout is found before anything is written.
  bp::tuple model_sizes(const bp::object & model_object)
  {
    const Model & model = extract_reference<Model>(model_object, "Model");
    return bp::make_tuple(model.nq, model.nv, model.njoints, model.nframes);
  }
} // namespace

BOOST_PYTHON_MODULE(_pinocchio_pass)
{
  bp::def("model_sizes", &model_sizes, bp::arg("model"), "(nq, nv, njoints, nframes) as the C++ object holds them.");
  bp::def(
    "pinocchio_pass", &pinocchio_pass,
    (bp::arg("model"), bp::arg("data"), bp::arg("frame_id"), bp::arg("configurations"), bp::arg("maps"),
     bp::arg("jacobians"), bp::arg("positions")),
    "Fill maps (K, 6, nv), jacobians (K, 6, nv) and positions (K, 3) or None for configurations (K, nq).");
  bp::def(
    "momentum_derivatives", &momentum_derivatives,
    (bp::arg("model"), bp::arg("data"), bp::arg("configurations"), bp::arg("velocities"), bp::arg("derivatives")),
    "Fill derivatives (K, 6, nv) with dh/dq of the centroidal momentum at configurations (K, nq), velocities (K, nv).");
  bp::scope().attr("PINOCCHIO_VERSION") = PINOCCHIO_VERSION;
}
