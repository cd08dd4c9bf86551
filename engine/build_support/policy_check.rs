// Checks of rules/policy.dl run by build.rs before the ascent macro sees
// the file, so that the known bad spots of the macro get a line number.
// Included (not a module) by engine/build.rs and engine/tests/policy_check.rs.

/// A relation declaration: (name, arity, line).
type Declaration = (String, usize, usize);
/// An error at a line of the rules file.
type LineError = (usize, String);

/// `relation name(T1, T2, ...);` declarations.
fn parse_relations(rules: &str) -> Result<Vec<Declaration>, LineError> {
    let mut out = Vec::new();
    for (i, raw) in rules.lines().enumerate() {
        let line = raw.split("//").next().unwrap_or("").trim();
        let rest = match line
            .strip_prefix("relation ")
            .or_else(|| line.strip_prefix("lattice "))
        {
            Some(r) => r.trim(),
            None => continue,
        };
        let Some(open) = rest.find('(') else {
            return Err((
                i + 1,
                format!("relation declaration without a column list: `{line}`"),
            ));
        };
        let name = rest[..open].trim().to_string();
        if name.is_empty() || !name.chars().all(|c| c.is_ascii_alphanumeric() || c == '_') {
            return Err((i + 1, format!("bad relation name `{name}`")));
        }
        let Some(close) = rest.rfind(')') else {
            return Err((i + 1, format!("relation `{name}`: missing `)`")));
        };
        let cols = &rest[open + 1..close];
        let mut depth = 0i32;
        let mut arity = if cols.trim().is_empty() { 0 } else { 1 };
        for c in cols.chars() {
            match c {
                '(' | '<' | '[' => depth += 1,
                ')' | '>' | ']' => depth -= 1,
                ',' if depth == 0 => arity += 1,
                _ => {}
            }
        }
        if cols.trim_end().ends_with(',') {
            arity -= 1;
        }
        if arity == 0 {
            return Err((
                i + 1,
                format!("relation `{name}` has no columns: ascent warns on nullary relations; give it a column (e.g. `{name}(i64)`)"),
            ));
        }
        if out
            .iter()
            .any(|(n, _, _): &(String, usize, usize)| *n == name)
        {
            return Err((i + 1, format!("relation `{name}` is declared twice")));
        }
        out.push((name, arity, i + 1));
    }
    Ok(out)
}

/// Known bad spots of the ascent macro, caught with a line number:
/// an aggregated variable that does not appear in the `in rel(..)` clause
/// makes the macro panic without saying where.
fn lint(rules: &str) -> Result<(), LineError> {
    for (i, raw) in rules.lines().enumerate() {
        let line = raw.split("//").next().unwrap_or("");
        let mut rest = line;
        while let Some(pos) = rest.find("agg ") {
            let clause = &rest[pos..];
            let Some(eq) = clause.find('=') else { break };
            let Some(in_pos) = clause.find(" in ") else {
                return Err((i + 1, "aggregate without `in relation(..)`".into()));
            };
            let call = &clause[eq + 1..in_pos];
            let arg = call
                .find('(')
                .and_then(|o| call.rfind(')').map(|c| call[o + 1..c].trim().to_string()))
                .unwrap_or_default();
            let target = &clause[in_pos + 4..];
            let target = match target.find(')') {
                Some(c) => &target[..=c],
                None => target,
            };
            for var in arg.split(',').map(str::trim).filter(|v| !v.is_empty()) {
                let bound = target
                    .split(|c: char| !(c.is_ascii_alphanumeric() || c == '_'))
                    .any(|tok| tok == var);
                if !bound {
                    return Err((
                        i + 1,
                        format!(
                            "aggregated variable `{var}` does not appear in `{}`",
                            target.trim()
                        ),
                    ));
                }
            }
            rest = &clause[in_pos + 4..];
        }
    }
    Ok(())
}

/// The rule names of the `candidate(priority, action, rule, ..)` heads, for
/// the fixtures' `last_rule` and `expect.rule`: a literal is itself; a name
/// made with `format!("continue_{plan}")` is the pattern `continue_*`.
/// Sorted, each once.
fn parse_rule_names(rules: &str) -> Vec<String> {
    let mut out = Vec::new();
    for raw in rules.lines() {
        let line = raw.split("//").next().unwrap_or("").trim();
        let Some(args) = line.strip_prefix("candidate(") else {
            continue;
        };
        // The third argument, split at commas outside brackets and quotes.
        let (mut depth, mut quoted, mut commas, mut start) = (0i32, false, 0, None);
        let mut third = None;
        for (k, c) in args.char_indices() {
            match c {
                '"' => quoted = !quoted,
                '(' | '[' | '{' if !quoted => depth += 1,
                ')' | ']' | '}' if !quoted => depth -= 1,
                ',' if !quoted && depth == 0 => {
                    commas += 1;
                    if commas == 2 {
                        start = Some(k + 1);
                    } else if commas == 3 {
                        third = start.map(|s| args[s..k].trim());
                        break;
                    }
                }
                _ => {}
            }
        }
        let Some(arg) = third else { continue };
        let Some(open) = arg.find('"') else { continue };
        let Some(len) = arg[open + 1..].find('"') else { continue };
        let mut name = String::new();
        let mut in_brace = false;
        for c in arg[open + 1..open + 1 + len].chars() {
            match c {
                '{' => {
                    in_brace = true;
                    name.push('*');
                }
                '}' => in_brace = false,
                _ if !in_brace => name.push(c),
                _ => {}
            }
        }
        if !name.is_empty() {
            out.push(name);
        }
    }
    out.sort();
    out.dedup();
    out
}
