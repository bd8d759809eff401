#pragma once
// What analysis may ask of a contact engine, as C++20 concepts (the habit of odeint's
// stepper categories: an algorithm asks for a capability, never for a concrete type).
//
//   ContactEngine       advance(State&, horizon) -> Event, event by event (run.hpp), the
//                       contact system it integrates (gaps, levers, body), and whether its
//                       events carry each foot's contact force integrated since the
//                       previous event (E::compliant; a rigid engine's carry the Newton
//                       impulses only, its sustained forces are the system's stuck forces).
//   LinearisableEngine  a ContactEngine that can give its exact linearisation
//                       (tangent_map.hpp): Lyapunov exponents, Floquet multipliers and
//                       Newton shooting need it. The rigid engine, for an uncoupled system.
//   TangentCarryingEngine  a ContactEngine that can map tangent vectors forward itself,
//                       advance(State&, horizon, CarriedTangent*) (carried_tangent.hpp):
//                       Lyapunov exponents need only that. The compliant engine (its flow
//                       is an ODE's, no closed form); the rigid engine under coupled friction.
// Whether an engine can for the system it was built with is a run-time answer:
// linearisable(engine) and carries_tangents(engine) (true unless the engine says otherwise,
// E::linearisable() / E::carries_tangents()); ask before calling.
#include <concepts>

#include "gallop/engine/carried_tangent.hpp"
#include "gallop/engine/contact_system.hpp"
#include "gallop/engine/event.hpp"
#include "gallop/engine/tangent_map.hpp"

namespace gallop {

template <class E>
concept ContactEngine = requires(const E& engine, State& state, const SimTime& horizon) {
  { engine.advance(state, horizon) } -> std::same_as<Event>;
  { engine.system() } -> std::same_as<const ContactSystem&>;
  { E::compliant } -> std::convertible_to<bool>;
};

template <class E>
concept LinearisableEngine = ContactEngine<E> && requires(const E& engine) {
  { engine.linearisation() } -> std::same_as<TangentModel>;
};

template <class E>
concept TangentCarryingEngine =
    ContactEngine<E> && requires(const E& engine, State& state, const SimTime& horizon, CarriedTangent* tangent) {
      { engine.advance(state, horizon, tangent) } -> std::same_as<Event>;
    };

template <LinearisableEngine E>
bool linearisable(const E& engine) {
  if constexpr (requires { { engine.linearisable() } -> std::convertible_to<bool>; }) return engine.linearisable();
  return true;
}

template <TangentCarryingEngine E>
bool carries_tangents(const E& engine) {
  if constexpr (requires { { engine.carries_tangents() } -> std::convertible_to<bool>; }) return engine.carries_tangents();
  return true;
}

}  // namespace gallop
