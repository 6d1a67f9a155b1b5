"""The asyncio engine of seqplan.

Owns the state store, the tick/runner, the effect watchdog, plan execution,
replanning, error handling and recovery, the driver protocol, the event bus and
the journal. Planners arrive through a protocol (dependency injection), so this
package never imports a solver directly.
"""
